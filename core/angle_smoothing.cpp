#include "core/angle_smoothing.h"

#include <algorithm>
#include <array>
#include <limits>

#include "core/geometry.h"
#include "core/link.h"
#include "core/relaxation.h"
#include "core/skeleton.h"

namespace dynremesh {

namespace {
// The smallest angle (radians) of the fan around a vertex at `p` with these neighbours in ring
// order (an interior vertex: each consecutive pair, and the last with the first, is a face).
double fan_min_angle(const Mesh& m, const Vec3& p, std::span<const VertexHandle> ring) {
  double out = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < ring.size(); ++i)
    out = std::min(out, min_angle(p, m.point(ring[i]), m.point(ring[(i + 1) % ring.size()])));
  return out;
}
}  // namespace

bool improve_ring_angles(RemeshContext& ctx, VertexHandle v, double floor_angle) {
  if (ctx.mesh.status(v).deleted() || ctx.mesh.is_boundary(v) || !ctx.is_active(v)) return false;
  if (ctx.skeleton && ctx.skeleton->role(v) != SkeletonRole::Free) return false;
  const MoveChooser choose = [&](const RingView& ring) -> std::optional<LinkPoint> {
    if (ring.neighbors.size() < 3) return std::nullopt;
    Vec2 centroid = Vec2::Zero();
    for (const Vec2& q : ring.neighbor_uv) centroid += q;
    centroid /= double(ring.neighbor_uv.size());
    double best = floor_angle;
    std::optional<LinkPoint> chosen;
    for (double t : {1.0, 0.5, 0.25, 0.125}) {
      const auto lp = ring.param.locate(ctx.domain, ring.p + (centroid - ring.p) * t);
      if (!lp) continue;
      const double angle = fan_min_angle(ctx.mesh, lift(ctx.domain, *lp), ring.neighbors);
      if (angle >= best) best = angle, chosen = lp;
    }
    return chosen;
  };
  return move_vertex(ctx, v, choose) == RelaxOutcome::Moved;
}

}  // namespace dynremesh
