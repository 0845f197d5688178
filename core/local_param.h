#pragma once
// Local parameterizations (thesis 3.1): a piecewise linear map Phi from a small disk-like set of
// domain triangles D_L (the local domain) to the plane. Through the link, a vertex of M and its
// 1-ring map to the plane too, where the relaxation operator works in 2D.
//
// A LocalParam is immutable once built and shared (std::shared_ptr) between the vertices that use
// it, so caching costs one pointer per vertex and a split vertex inherits its parent's map.
#include <array>
#include <boost/container/small_vector.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "core/domain.h"
#include "core/geometry.h"
#include "core/link.h"

namespace dynremesh {

class LocalParam {
 public:
  enum class Kind { Projection, ShapePreserving, Circle, Region };

  Kind kind() const { return kind_; }
  const std::vector<int>& faces() const { return faces_; }  // D faces, sorted
  int num_faces() const { return static_cast<int>(faces_.size()); }
  bool contains_face(int d_face) const { return local_face(d_face) >= 0; }
  int local_face(int d_face) const;
  int local_vertex(int d_vertex) const;
  // The 2D triangle of local face i.
  void triangle(int i, Vec2 (&t)[3]) const;
  int domain_face(int i) const { return faces_[i]; }
  // Local face i's bounding box in the plane (min x, min y, max x, max y), from its corners:
  // computed when asked rather than stored, since every vertex of M keeps a map (the cache) and
  // stored boxes were the largest part of them (about 100 MiB of a remesh of igea).
  std::array<double, 4> box(int i) const;
  static bool boxes_overlap(const std::array<double, 4>& a, const std::array<double, 4>& b) {
    return !(a[2] < b[0] || b[2] < a[0] || a[3] < b[1] || b[3] < a[1]);
  }
  static std::array<double, 4> box_of(const Vec2 (&t)[3]) {
    return {std::min({t[0].x(), t[1].x(), t[2].x()}), std::min({t[0].y(), t[1].y(), t[2].y()}),
            std::max({t[0].x(), t[1].x(), t[2].x()}), std::max({t[0].y(), t[1].y(), t[2].y()})};
  }

  // The local faces whose parameter box overlaps the box (min x, min y, max x, max y), ascending.
  // Large maps (a modeling region's, approach 2) answer from a uniform grid; small ones list all.
  void faces_near(const std::array<double, 4>& box, std::vector<int>& out) const;
  bool has_grid() const { return !cell_start_.empty(); }  // faces_near answers from a grid
  // The scan of every face that faces_near does without a grid: visit(i, corners, box) for each
  // local face whose box overlaps `box`, ascending (callers that also need the corners and box
  // get them without reading the face again).
  template <class Visit>
  void scan_faces_near(const std::array<double, 4>& box, Visit&& visit) const {
    for (int i = 0; i < num_faces(); ++i) {
      Vec2 t[3];
      triangle(i, t);
      const auto b = box_of(t);
      if (boxes_overlap(b, box)) visit(i, t, b);
    }
  }

  // How much local face i changed shape since the map was built (Domain::strain against its edge
  // lengths then). The 2D positions stay a fold-free, one-to-one map of a moved face whatever its
  // shape; the strain says how far the map has drifted from the flattening it was built as.
  double strain(const Domain& d, int i) const { return d.strain(faces_[i], built_lengths(d, i)); }
  // The squared 3D edge lengths of local face i when the map was built (strain's reference). A
  // map built on D as it was loaded reads them from D (Domain::loaded_squared_edge_lengths); only
  // maps built after D moved keep their own: a batch remesh, whose D never moves, keeps none
  // (they were a quarter of the cache's memory).
  const std::array<double, 3>& built_lengths(const Domain& d, int i) const {
    return built_lengths_.empty() ? d.loaded_squared_edge_lengths(faces_[i]) : built_lengths_[i];
  }

  // Phi of a link point; nullopt when the point is outside the local domain. A point on an edge
  // or vertex of D maps through any local triangle that shares that edge or vertex.
  std::optional<Vec2> map(const Domain& d, const LinkPoint& lp) const;
  // Phi^-1: the link point of a parameter point, or nullopt when outside the local domain.
  std::optional<LinkPoint> locate(const Domain& d, const Vec2& p) const;

 private:
  friend class LocalParamBuilder;
  Kind kind_ = Kind::Projection;
  std::vector<int> faces_;                         // sorted D face indices
  std::vector<std::array<int, 3>> local_corners_;  // local vertex indices per face
  std::vector<int> vertices_;                      // D vertex indices, sorted
  std::vector<Vec2> uv_;                           // parallel to vertices_
  // Squared 3D edge lengths when built, if D had moved by then (else empty: D's loaded ones).
  std::vector<std::array<double, 3>> built_lengths_;
  // A uniform grid of face boxes for large maps (empty cell_start_: none): cell c = j nx + i at
  // grid_x0_ + i grid_cell_, grid_y0_ + j grid_cell_ lists the faces overlapping it, ascending,
  // in cell_faces_[cell_start_[c] .. cell_start_[c + 1]) (flat: one allocation, not one per cell).
  double grid_x0_ = 0, grid_y0_ = 0, grid_cell_ = 0;
  int grid_nx_ = 0, grid_ny_ = 0;
  std::vector<int> cell_start_, cell_faces_;
  // Per face: the first cell it is listed in (its lowest i and j), and its box (kept for the
  // grid's maps only: there are few of them, and faces_near reads a box per listed face, which
  // recomputed from the corners was most of a region map's queries).
  std::vector<std::array<int, 2>> first_cell_;
  std::vector<std::array<double, 4>> grid_boxes_;
  // With LocalParamOptions::dense_index: per D face its local face, -1 when not in the map.
  std::vector<int> dense_face_;
};

using LocalParamPtr = std::shared_ptr<const LocalParam>;

struct LocalParamOptions {
  // Below this opening angle of the normal cone of D_L a projection to the fitting plane is used
  // (cheap and nearly isometric); above it Floater's shape-preserving map (thesis 3.1, Fig. 3.2).
  double projection_cone_degrees = 25.0;
  // Local domains larger than this are refused (the vertex is skipped this iteration).
  int max_faces = 4000;
  // Map the boundary of D_L to a circle instead of projecting it to a plane: always valid (Tutte),
  // used after repeated failures (thesis 3.1).
  bool circle_boundary = false;
  // When the map folds, retry with the circle at once instead of after repeated failures: on the
  // same faces, in the same factored system (only the boundary changes, shape_preserving.h).
  bool circle_on_first_fold = true;
  // When D moves (an edit, thesis 4.4.5), a cached map is kept while every face of it has a
  // strain (LocalParam::strain) of at most this, and rebuilt beyond it; negative: every map
  // holding a moved face is dropped. 5 %: the builder itself accepts projections of faces up to
  // 25 degrees off the fitting plane, i.e. up to 1 - cos 25 = 9.4 % shorter in the map, so a map
  // whose faces stretched by at most 5 % is still within the distortion a fresh map may have.
  double keep_strain = 0.05;
  // Number the map's faces through an index over all of D (one int per D face) instead of a
  // binary search in its sorted list: for the few maps that serve many vertices (a region's,
  // where local_face was most of a relaxation's work outside the clipping).
  bool dense_index = false;
};

enum class LocalParamStatus { Ok, NotDisk, TooLarge, Folded };
// A status in words, for messages.
const char* status_name(LocalParamStatus status);

struct LocalParamResult {
  LocalParamPtr param;
  LocalParamStatus status = LocalParamStatus::Ok;
  // The projected boundary folded and the circle was tried
  // (LocalParamOptions::circle_on_first_fold).
  bool circle_after_fold = false;
};

// Builds the minimal local domain around `center` (a point of D): grows a connected set of D faces
// outward from `start` (nearest face centroids first, so the domain stays a small geodesic disk)
// until it contains every face in `required` and some face containing each of `points` (a point
// on a D vertex or edge needs only one face around it), makes sure it is a topological disk, and
// parameterizes it.
LocalParamResult build_local_param(const Domain& d, const Vec3& center, std::span<const int> start,
                                   std::span<const int> required, std::span<const LinkPoint> points,
                                   const LocalParamOptions& opt);

// A map of the given D faces (a topological disk) with 2D positions chosen by the caller (the
// region parameterization of thesis 4.4.5, approach 2). `place` gets the sorted D vertices of the
// faces, each face's corners as indices into them, and the boundary loop (indices,
// counter-clockwise), and fills uv (one per vertex); it returns false when it cannot.
// Status NotDisk when the faces are no disk, Folded when `place` fails or a triangle folds.
using UvPlacer = std::function<bool(const std::vector<int>& vertices,
                                    const std::vector<std::array<int, 3>>& corners,
                                    const std::vector<int>& loop, std::vector<Vec2>& uv)>;
LocalParamResult build_param_with(const Domain& d, std::vector<int> faces, const UvPlacer& place);

// The faces of D that contain a link point: one face inside, two on an edge, the 1-ring on a
// vertex (D_L^v in the thesis, Fig. 3.1).
using FaceList = boost::container::small_vector<int, 8>;  // inline: a D vertex has ~6 faces
FaceList faces_containing(const Domain& d, const LinkPoint& lp);

}  // namespace dynremesh
