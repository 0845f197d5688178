#pragma once
// The domain D: the input mesh, over which M is remeshed. Flat per-face arrays (corners,
// neighbours across edges, normals, areas) make the hot paths (link lifting, local domain growth)
// cheap and keep D's handles stable: D is never garbage collected. D's connectivity is fixed;
// its vertex positions may change (an edit, thesis 4.4.5 approach 1) through move_vertices, which
// refreshes the derived data.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

// strain(f, reference) <= tolerance, given face f's squared edge lengths `now`, decided without
// a square root for all but the lengths within a hair of the tolerance (and then exactly as
// strain() computes it): a drag of D tests every moved face of every cached map over it.
bool strain_within(const std::array<double, 3>& now, const std::array<double, 3>& reference,
                   double tolerance);

// How far inside the tolerance face lengths `now` are against `reference`, as a factor: the
// largest g such that each ratio now / reference of squared edge lengths may still grow or shrink
// by g and stay within the band strain_within decides by its bounds alone (1e-12 inside the
// tolerance). Above 1 inside that band; 0 when the tolerance is off or a zero-length edge grew.
double strain_headroom(const std::array<double, 3>& now, const std::array<double, 3>& reference,
                       double tolerance);

class Domain {
 public:
  explicit Domain(Mesh mesh);

  const Mesh& mesh() const { return mesh_; }
  int num_faces() const { return static_cast<int>(corners_.size()); }

  // Corner vertex indices of face f in its halfedge order.
  const std::array<int, 3>& corners(int f) const { return corners_[f]; }
  // The face across the edge (corner k, corner k+1) of f, or -1 on D's boundary.
  int neighbor(int f, int k) const { return neighbors_[f][k]; }
  const Vec3& normal(int f) const { return normals_[f]; }  // unit length (zero if degenerate)
  double area(int f) const { return areas_[f]; }
  const std::vector<double>& areas() const { return areas_; }  // per face, as area(f)
  const Vec3& centroid(int f) const { return centroids_[f]; }  // kept: local domains grow by it
  const Vec3& point(int v) const { return mesh_.point(VertexHandle(v)); }
  bool is_boundary_vertex(int v) const { return mesh_.is_boundary(VertexHandle(v)); }
  // Faces around D vertex v (one-ring), in circulator order.
  const std::vector<int>& vertex_faces(int v) const { return vertex_faces_[v]; }
  double bbox_diagonal() const { return diagonal_; }
  // An id of D's geometry, unique across all domains of the process and renewed by every
  // move_vertices that moves something: what caches of derived data key on.
  std::uint64_t revision() const { return revision_; }
  // Computed when asked (the setting-up of a target length asks, once): keeping it up to date
  // cost every move of D a pass over all of D's edges.
  double mean_edge_length() const;
  // Squared lengths of face f's edges (corner k to corner k+1), the reference for strain(); kept
  // with the normals and areas, since a drag reads each moved face's from many local maps.
  const std::array<double, 3>& squared_edge_lengths(int f) const { return lengths_[f]; }
  // The same as D was loaded, before any move_vertices (the reference of the local maps built
  // on it: LocalParam::built_lengths); kept apart only once D moved.
  const std::array<double, 3>& loaded_squared_edge_lengths(int f) const {
    return loaded_lengths_.empty() ? lengths_[f] : loaded_lengths_[f];
  }
  // Whether move_vertices has moved anything since D was loaded.
  bool moved() const { return !loaded_lengths_.empty(); }
  // How much face f changed shape since its edges had the `reference` squared lengths: the
  // largest relative change of an edge length, |l / l_ref - 1| (0 for a rigid motion; a triangle
  // is fixed up to a rigid motion by its edge lengths). Infinite for a reference edge of length 0.
  double strain(int f, const std::array<double, 3>& reference) const;

  // For a face the last move_vertices changed: the largest factor by which one of its squared
  // edge lengths grew or shrank in that move, max over edges of max(now / before, before / now)
  // (1 for an edge of length 0 that stayed so, infinite for one that did not). Strains against
  // any reference change by at most this factor in the move: what lets a cache of maps keep a
  // bound on each map's strain without reading its faces (LocalParamCache::domain_moved).
  double last_growth(int f) const { return growth_[f]; }

  // A partition of D's faces into patches of at most kPatchFaces edge-connected faces (grown
  // breadth-first in face order when D is built; from the connectivity alone, so moves keep it).
  // Whatever is derived from a few faces of D (a local map) can name the patches it touches in a
  // few bytes, and a move of D is judged for it by those bytes (LocalParamCache::domain_moved).
  static constexpr int kPatchFaces = 128;
  int patch(int f) const { return patches_[f]; }
  int num_patches() const { return static_cast<int>(patch_sizes_.size()); }
  int patch_size(int p) const { return patch_sizes_[p]; }

  // Moves D vertices to new positions (parallel spans) and refreshes what derives from them:
  // the normals and areas of their faces and the bounding box diagonal.
  // A position equal to the current one is no move. Returns the faces with a moved corner,
  // sorted. Throws InputError (nothing changed) for an index out of range, a repeated index, a
  // non-finite position or spans of different sizes.
  std::vector<int> move_vertices(std::span<const int> vertices, std::span<const Vec3> positions);

 private:
  void update_face(int f);
  void update_extent();
  void build_patches();

  Mesh mesh_;
  std::vector<std::array<int, 3>> corners_;
  std::vector<std::array<int, 3>> neighbors_;
  std::vector<Vec3> normals_;
  std::vector<double> areas_;
  std::vector<Vec3> centroids_;
  std::vector<std::array<double, 3>> lengths_;         // squared edge lengths
  std::vector<std::array<double, 3>> loaded_lengths_;  // lengths_ before the first move, then
  std::vector<std::vector<int>> vertex_faces_;
  std::vector<double> growth_;    // per face, for the faces of the last move (last_growth)
  std::vector<int> patches_;      // per face
  std::vector<int> patch_sizes_;  // per patch
  std::uint64_t revision_ = 0;
  double diagonal_ = 0;
};

}  // namespace dynremesh
