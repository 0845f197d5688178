#pragma once
// Small geometric helpers shared by the engine modules (2D parameter-plane predicates, triangle
// measures). Kept header-only and inline: they sit on the relaxation hot path.
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "core/mesh.h"

namespace dynremesh {

using Vec2 = Eigen::Vector2d;

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Twice the signed area of the 2D triangle (a, b, c); positive when counter-clockwise.
inline double orient2d(const Vec2& a, const Vec2& b, const Vec2& c) { return cross2(b - a, c - a); }

// Barycentric coordinates of p in the 2D triangle (a, b, c). The triangle must not be degenerate.
inline Eigen::Vector3d barycentric2d(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  const double area = orient2d(a, b, c);
  const double u = orient2d(p, b, c) / area;
  const double v = orient2d(a, p, c) / area;
  return {u, v, 1.0 - u - v};
}

inline Vec3 triangle_normal_unnormalized(const Vec3& a, const Vec3& b, const Vec3& c) {
  return OpenMesh::cross(b - a, c - a);
}

inline double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * triangle_normal_unnormalized(a, b, c).norm();
}

// The three corner positions of a triangle of m.
// Distance from p to the segment a-b (to a, if a == b).
inline double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  const double t = len2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + ab * t)).norm();
}

inline std::array<Vec3, 3> face_corners(const Mesh& m, FaceHandle f) {
  auto it = m.cfv_begin(f);
  std::array<Vec3, 3> c;
  c[0] = m.point(*it++);
  c[1] = m.point(*it++);
  c[2] = m.point(*it);
  return c;
}

// The smallest interior angle (radians) of the triangle a, b, c; 0 when it is degenerate.
double min_angle(const Vec3& a, const Vec3& b, const Vec3& c);

inline double face_min_angle(const Mesh& m, FaceHandle f) {
  const auto p = face_corners(m, f);
  return min_angle(p[0], p[1], p[2]);
}

// Area of the intersection of a convex polygon (counter-clockwise) with a counter-clockwise 2D
// triangle, by Sutherland-Hodgman clipping. Used to measure how much of a domain triangle an
// M-triangle covers in a local parameterization.
double clipped_area(const Vec2 (&triangle)[3], const Vec2 (&clip)[3]);

}  // namespace dynremesh
