#include "core/crease_scale.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_set>
#include <utility>

#include "core/geometry.h"

namespace dynremesh {

namespace {
Vec3 centroid(const Mesh& d, FaceHandle f) {
  const auto c = face_corners(d, f);
  return (c[0] + c[1] + c[2]) / 3.0;
}

double angle_degrees_between(const Vec3& a, const Vec3& b) {
  const double la = a.norm(), lb = b.norm();
  if (!(la > 0 && lb > 0)) return 0.0;
  return std::acos(std::clamp(OpenMesh::dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
}
}  // namespace

double crease_angle_at_scale(const Mesh& d, EdgeHandle e, double radius) {
  if (d.is_boundary(e)) return 0.0;
  const auto h = d.halfedge_handle(e, 0);
  const FaceHandle f0 = d.face_handle(h), f1 = d.opposite_face_handle(h);
  const Vec3 a = d.point(d.from_vertex_handle(h)), b = d.point(d.to_vertex_handle(h));
  const Vec3 mid = (a + b) * 0.5, along = (b - a).normalized();
  // Across e, from f1's side to f0's, orthogonal to e.
  Vec3 across = centroid(d, f0) - centroid(d, f1);
  across -= along * OpenMesh::dot(across, along);
  Vec3 side[2] = {Vec3(0, 0, 0), Vec3(0, 0, 0)};
  // Each face with its centroid, measured once: for the radius test when it is reached and for
  // its side when it is taken.
  std::unordered_set<int> seen{f0.idx(), f1.idx()};
  std::deque<std::pair<FaceHandle, Vec3>> queue{{f0, centroid(d, f0)}, {f1, centroid(d, f1)}};
  while (!queue.empty()) {
    const auto [f, at] = queue.front();
    queue.pop_front();
    const auto c = face_corners(d, f);
    const Vec3 normal = triangle_normal_unnormalized(c[0], c[1], c[2]);  // |n| = 2 area
    const bool first = f == f0 || (f != f1 && OpenMesh::dot(at - mid, across) >= 0);
    side[first ? 0 : 1] += normal;
    for (auto fh : d.fh_range(f)) {
      if (d.edge_handle(fh) == e) continue;
      const FaceHandle g = d.opposite_face_handle(fh);
      if (!g.is_valid() || seen.count(g.idx())) continue;
      const Vec3 cg = centroid(d, g);
      if ((cg - mid).norm() > radius) continue;
      seen.insert(g.idx());
      queue.emplace_back(g, cg);
    }
  }
  return angle_degrees_between(side[0], side[1]);
}

void drop_creases_flat_at_scale(const Mesh& d, std::vector<char>& feature, double angle_degrees,
                                double radius) {
  // Decided on D's geometry alone, so the order of the edges does not matter.
  std::vector<EdgeHandle> flat;
  for (auto e : d.edges())
    if (feature[e.idx()] && crease_angle_at_scale(d, e, radius) <= angle_degrees) flat.push_back(e);
  for (auto e : flat) feature[e.idx()] = 0;
}

}  // namespace dynremesh
