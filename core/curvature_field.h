#pragma once
// The hierarchical curvature field of feature snapping (thesis 3.3.1). Curvature at a vertex is
// the sum of the dihedral angles of its edges (a cube: 3π/2 at corners, π on edges, 0 on faces).
// The thesis bisects D's edges first, so that an edge between two curved vertices across a flat
// region does not read as curved by interpolation; we bisect every edge of a private copy of D
// (1-to-4 per face, D itself is untouched). The values are low-pass filtered (averaging over
// 1-rings, then truncating the tail) level after level, and the field is the maximum over the
// levels: sharp at features, with a wide support that lets distant vertices find them.
#include <span>
#include <vector>

#include "core/domain.h"
#include "core/link.h"

namespace dynremesh {

class CurvatureField {
 public:
  explicit CurvatureField(const Domain& d, int filter_levels = 5);

  // The field at a point of D.
  double at(const LinkPoint& lp) const;
  // At parameter t of D's edge from vertex a to vertex b (an edge of D).
  double on_edge(int a, int b, double t) const;
  double at_vertex(int v) const { return value_[v]; }
  // Whether D vertex v is a local maximum among `others` (D vertices) at every filter level: a
  // maximum that persists across the scales is a feature, one that smoothing removes is noise.
  bool persistent_maximum(int v, std::span<const int> others) const;
  // Whether D's interior edge a-b is a ridge of the field at every level: its midpoint above the
  // vertices opposite it in its two faces (the 2D analogue of persistent_maximum).
  bool persistent_ridge(int a, int b) const;
  // The field's gradient (3D, tangent to D) at a point of D.
  Vec3 gradient(const LinkPoint& lp) const;

 private:
  // The refined triangle holding lp: its three refined vertex ids and lp's barycentrics there.
  void refined(const LinkPoint& lp, std::array<int, 3>& ids, Vec3& bary) const;
  int midpoint(int a, int b) const;
  const Domain& d_;
  std::vector<Vec3> points_;                 // refined vertices: D's, then one per D edge
  std::vector<double> value_;                // the field at the refined vertices
  std::vector<std::vector<double>> levels_;  // each filter level, finest first
};

}  // namespace dynremesh
