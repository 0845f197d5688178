#include "core/self_intersections.h"

#include <array>
#include <cmath>

#include "core/geometry.h"

namespace dynremesh {

namespace {

using OpenMesh::cross;
using OpenMesh::dot;

int sign(double x) { return (x > 0.0) - (x < 0.0); }

// Sign of the volume of the tetrahedron (a, b, c, d): which side of plane abc d is on.
int orient3d(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  return sign(dot(cross(b - a, c - a), d - a));
}

struct Vec2 {
  double x, y;
};

int orient2d(const Vec2& a, const Vec2& b, const Vec2& c) {
  return sign((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
}

bool on_segment_2d(const Vec2& a, const Vec2& b, const Vec2& p) {
  return std::min(a.x, b.x) <= p.x && p.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= p.y &&
         p.y <= std::max(a.y, b.y);
}

bool segments_intersect_2d(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orient2d(a, b, c), o2 = orient2d(a, b, d);
  const int o3 = orient2d(c, d, a), o4 = orient2d(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment_2d(a, b, c)) || (o2 == 0 && on_segment_2d(a, b, d)) ||
         (o3 == 0 && on_segment_2d(c, d, a)) || (o4 == 0 && on_segment_2d(c, d, b));
}

bool point_in_triangle_2d(const Vec2& p, const std::array<Vec2, 3>& t) {
  const int s0 = orient2d(t[0], t[1], p), s1 = orient2d(t[1], t[2], p),
            s2 = orient2d(t[2], t[0], p);
  return (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
}

// Coplanar triangles: drop the dominant axis of the normal and test in 2D (edges cross, or one
// triangle contains a corner of the other).
bool coplanar_triangles_intersect(const std::array<Vec3, 3>& p, const std::array<Vec3, 3>& q) {
  const Vec3 n = cross(p[1] - p[0], p[2] - p[0]);
  int drop = 0;
  if (std::abs(n[1]) > std::abs(n[drop])) drop = 1;
  if (std::abs(n[2]) > std::abs(n[drop])) drop = 2;
  const int u = (drop + 1) % 3, v = (drop + 2) % 3;
  std::array<Vec2, 3> p2, q2;
  for (int i = 0; i < 3; ++i) {
    p2[i] = {p[i][u], p[i][v]};
    q2[i] = {q[i][u], q[i][v]};
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (segments_intersect_2d(p2[i], p2[(i + 1) % 3], q2[j], q2[(j + 1) % 3])) return true;
  return point_in_triangle_2d(p2[0], q2) || point_in_triangle_2d(q2[0], p2);
}

// Whether segment (a, b) meets triangle t, for a segment not lying in t's plane.
bool segment_meets_triangle(const Vec3& a, const Vec3& b, const std::array<Vec3, 3>& t) {
  const int sa = orient3d(t[0], t[1], t[2], a);
  const int sb = orient3d(t[0], t[1], t[2], b);
  if (sa * sb > 0 || (sa == 0 && sb == 0)) return false;
  // The segment crosses the plane; it hits the triangle if it passes on the same side of all
  // three edges (as seen along the segment).
  const int e0 = orient3d(a, b, t[0], t[1]);
  const int e1 = orient3d(a, b, t[1], t[2]);
  const int e2 = orient3d(a, b, t[2], t[0]);
  return (e0 >= 0 && e1 >= 0 && e2 >= 0) || (e0 <= 0 && e1 <= 0 && e2 <= 0);
}

bool is_degenerate(const std::array<Vec3, 3>& c) {
  return !(cross(c[1] - c[0], c[2] - c[0]).sqrnorm() > 0.0);
}

bool share_vertex(const Mesh& mesh, FaceHandle f, FaceHandle g) {
  for (const auto v : mesh.fv_range(f))
    for (const auto w : mesh.fv_range(g))
      if (v == w) return true;
  return false;
}

}  // namespace

bool triangles_intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& q0,
                         const Vec3& q1, const Vec3& q2) {
  const std::array<Vec3, 3> p = {p0, p1, p2};
  const std::array<Vec3, 3> q = {q0, q1, q2};
  // All of q on one strict side of p's plane (or vice versa): no contact.
  const int s0 = orient3d(p0, p1, p2, q0), s1 = orient3d(p0, p1, p2, q1),
            s2 = orient3d(p0, p1, p2, q2);
  if ((s0 > 0 && s1 > 0 && s2 > 0) || (s0 < 0 && s1 < 0 && s2 < 0)) return false;
  if (s0 == 0 && s1 == 0 && s2 == 0) return coplanar_triangles_intersect(p, q);
  const int t0 = orient3d(q0, q1, q2, p0), t1 = orient3d(q0, q1, q2, p1),
            t2 = orient3d(q0, q1, q2, p2);
  if ((t0 > 0 && t1 > 0 && t2 > 0) || (t0 < 0 && t1 < 0 && t2 < 0)) return false;
  // Not coplanar: the contact set lies on the line where the planes meet, and one of its ends is
  // where an edge of one triangle meets the other triangle.
  for (int i = 0; i < 3; ++i) {
    if (segment_meets_triangle(p[i], p[(i + 1) % 3], q)) return true;
    if (segment_meets_triangle(q[i], q[(i + 1) % 3], p)) return true;
  }
  return false;
}

std::size_t count_self_intersections(const Mesh& mesh, const AabbTree& tree) {
  std::size_t count = 0;
  std::vector<FaceHandle> candidates;
  for (const auto f : mesh.faces()) {
    const auto cf = face_corners(mesh, f);
    if (is_degenerate(cf)) continue;
    Box3 box;
    for (const auto& c : cf) box.add(c);
    candidates.clear();
    tree.faces_overlapping(box, candidates);
    for (const auto g : candidates) {
      if (g.idx() <= f.idx()) continue;  // each unordered pair once
      if (share_vertex(mesh, f, g)) continue;
      const auto cg = face_corners(mesh, g);
      if (is_degenerate(cg)) continue;
      if (triangles_intersect(cf[0], cf[1], cf[2], cg[0], cg[1], cg[2])) ++count;
    }
  }
  return count;
}

}  // namespace dynremesh
