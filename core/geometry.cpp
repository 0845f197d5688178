#include "core/geometry.h"

#include <algorithm>
#include <array>

namespace dynremesh {

namespace {
// A triangle clipped by three half-planes has at most 6 vertices; 9 leaves room for rounding.
constexpr int kMaxPolygon = 9;

struct Point2 {
  double x, y;
};

// Twice the signed area of (a, b, p): the same arithmetic as orient2d, on plain doubles.
double side(const Point2& a, const Point2& b, const Point2& p) {
  return (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
}

// Sutherland-Hodgman against the half-plane left of a->b, from `in` (n points) into `out`.
// Each point's side is computed once; a polygon wholly on one side is kept or dropped without
// interpolation. This runs a few million times per remesh (coverage measurement): plain arrays,
// no copies.
int clip_half_plane(const Point2* in, int n, const Point2& a, const Point2& b, Point2* out) {
  double s[kMaxPolygon];
  int left = 0;
  for (int i = 0; i < n; ++i) left += (s[i] = side(a, b, in[i])) >= 0;
  if (left == 0) return 0;
  if (left == n) {
    std::copy(in, in + n, out);
    return n;
  }
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const int j = i + 1 == n ? 0 : i + 1;
    const Point2& p = in[i];
    if (s[i] >= 0 && m < kMaxPolygon) out[m++] = p;
    if ((s[i] >= 0) != (s[j] >= 0) && m < kMaxPolygon) {
      const double r = s[i] / (s[i] - s[j]);
      out[m++] = {p.x + (in[j].x - p.x) * r, p.y + (in[j].y - p.y) * r};
    }
  }
  return m;
}

double polygon_area(const Point2* v, int n) {
  double twice = 0;
  for (int i = 0; i < n; ++i) {
    const Point2& p = v[i];
    const Point2& q = v[i + 1 == n ? 0 : i + 1];
    twice += p.x * q.y - p.y * q.x;
  }
  return 0.5 * twice;
}
}  // namespace

double min_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  auto angle = [](const Vec3& p, const Vec3& q, const Vec3& r) {
    const Vec3 u = q - p, w = r - p;
    const double d = u.norm() * w.norm();
    return d > 0 ? std::acos(std::clamp(OpenMesh::dot(u, w) / d, -1.0, 1.0)) : 0.0;
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)});
}

double clipped_area(const Vec2 (&triangle)[3], const Vec2 (&clip)[3]) {
  Point2 a[kMaxPolygon], b[kMaxPolygon];
  Point2 c[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = {triangle[k].x(), triangle[k].y()};
    c[k] = {clip[k].x(), clip[k].y()};
  }
  int n = 3;
  Point2* in = a;
  Point2* out = b;
  for (int k = 0; k < 3 && n > 0; ++k) {
    n = clip_half_plane(in, n, c[k], c[k == 2 ? 0 : k + 1], out);
    std::swap(in, out);
  }
  return n >= 3 ? std::max(0.0, polygon_area(in, n)) : 0.0;
}

}  // namespace dynremesh
