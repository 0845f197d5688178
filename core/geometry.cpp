#include "core/geometry.h"

#include <array>

namespace dynremesh {

namespace {
// A triangle clipped by three half-planes has at most 6 vertices; 9 leaves room for rounding.
struct SmallPolygon {
  std::array<Vec2, 9> v;
  int n = 0;
  void push(const Vec2& p) {
    if (n < 9) v[n++] = p;
  }
};

SmallPolygon clip_half_plane(const SmallPolygon& in, const Vec2& a, const Vec2& b) {
  SmallPolygon out;
  for (int i = 0; i < in.n; ++i) {
    const Vec2& p = in.v[i];
    const Vec2& q = in.v[(i + 1) % in.n];
    const double sp = orient2d(a, b, p);
    const double sq = orient2d(a, b, q);
    if (sp >= 0) out.push(p);
    if ((sp >= 0) != (sq >= 0)) out.push(p + (q - p) * (sp / (sp - sq)));
  }
  return out;
}

double polygon_area(const SmallPolygon& poly) {
  double twice = 0;
  for (int i = 0; i < poly.n; ++i) twice += cross2(poly.v[i], poly.v[(i + 1) % poly.n]);
  return 0.5 * twice;
}
}  // namespace

double clipped_area(const Vec2 (&triangle)[3], const Vec2 (&clip)[3]) {
  SmallPolygon poly;
  for (const auto& p : triangle) poly.push(p);
  for (int k = 0; k < 3 && poly.n > 0; ++k)
    poly = clip_half_plane(poly, clip[k], clip[(k + 1) % 3]);
  return poly.n >= 3 ? std::max(0.0, polygon_area(poly)) : 0.0;
}

}  // namespace dynremesh
