#pragma once
// Region-restricted remeshing (thesis 4.1): only a region of D is remeshed, the rest of M stays
// bit-for-bit unchanged, and the remeshed part stays connected to it with no stitching, because
// nothing outside is ever touched. A Hub client enforces it with vetoes, so every strategy (DCM,
// sliver mending, snapping) obeys it without knowing about it:
//   - an M vertex is *inside* when its point lies in the region (a set of D faces: its link face
//     is one of them; a ball: its position is within the radius);
//   - it is *free* when it and all its neighbours are inside; an inside vertex with a neighbour
//     outside is a border vertex and stays fixed, like the vertices outside;
//   - moves: only free vertices, and only to points inside; flips and splits: all four vertices
//     of the edge's two triangles inside (so a new vertex is free); collapses: `from` free and
//     `to` inside; face splits: the three corners inside.
// The work of a step follows the region (the thesis' point of remeshing only a region): with
// Remesher::reset_focus (focus_on(region_faces(d, spec))) the steps visit only the M vertices
// inside the region, which hold every vertex the guard lets change; unfocused, every step plans
// and tests all of M and the guard refuses most of it (kitten, a 295-face ball region, 5
// iterations: 0.77 s unfocused, 0.10 s focused on the region's faces and two rings around them,
// which the inside-only focus cuts further: README). The faster path of one
// parameterization for a whole small region (4.1, last part) is Remesher::use_region_map; with
// the local maps cached it is not faster here (README, region-restricted remeshing).
#include <optional>
#include <vector>

#include "core/domain.h"
#include "core/dynamic.h"

namespace dynremesh {

struct RegionSpec {
  std::vector<int> faces;      // D face indices (empty: no face set)
  std::optional<Vec3> center;  // a ball (with radius)
  double radius = 0;
  bool empty() const { return faces.empty() && !center; }
  // Throws InputError for a face index out of range, a bad radius, or both kinds at once.
  void validate(const Domain& d) const;
};

// The D faces under the region: the face set itself, or for a ball every face with a corner within
// the radius plus D's longest edge (a superset of the link faces of the M vertices inside).
std::vector<int> region_faces(const Domain& d, const RegionSpec& spec);

class RegionGuard : public InfoBase {
 public:
  // An empty spec vetoes nothing (the whole of D is the region).
  RegionGuard(const Mesh& m, const Domain& d, LinkProperty link, const RegionSpec& spec);

  // Replaces the region between steps (the service's SetRegion); validated first, nothing changes
  // on an InputError. Empty: vetoes nothing.
  void set_spec(const Domain& d, const RegionSpec& spec);
  const RegionSpec& spec() const { return spec_; }

  bool inside(VertexHandle v) const;
  bool is_free(VertexHandle v) const;

  bool pre_flip(const OpData& d) override;
  bool pre_split(const OpData& d) override;
  bool pre_collapse(const OpData& d) override;
  bool pre_face_split(const OpData& d) override;
  bool pre_move(const OpData& d) override;

 private:
  bool contains(const LinkPoint& lp, const Vec3& p) const;
  bool quad_inside(const OpData& d) const;
  const Mesh& m_;
  LinkProperty link_;
  RegionSpec spec_;
  std::vector<char> face_in_;  // per D face, for a face set
};

}  // namespace dynremesh
