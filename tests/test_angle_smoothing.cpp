// The angle-improving move of the sliver mending (core/angle_smoothing.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angle_smoothing.h"
#include "core/geometry.h"
#include "core/remesher.h"
#include "test_mesh_fixtures.h"

namespace dynremesh {
namespace {

double ring_min_angle_degrees(const Mesh& m, VertexHandle v) {
  double out = std::numeric_limits<double>::max();
  for (auto f : m.vf_range(v)) out = std::min(out, face_min_angle(m, f));
  return out * 180 / M_PI;
}

// A flat 6 x 6 grid remeshed at its own spacing, with one interior vertex pushed most of the
// way towards a neighbour: its ring has slivers.
struct PushedVertex {
  Remesher r{test::flat_grid(6), [] {
               RemeshParams p;
               p.targets = EdgeTargets::from_length(1.0 / 6);
               return p;
             }()};
  VertexHandle v{3 * 7 + 3};  // (3, 3) of the 7 x 7 vertices
  PushedVertex() {
    const auto outcome = r.move(v, [&](const RingView& ring) {
      return ring.param.locate(r.domain(), ring.p + (ring.neighbor_uv[0] - ring.p) * 0.7);
    });
    EXPECT_EQ(outcome, RelaxOutcome::Moved);
  }
};

TEST(AngleSmoothing, MovesAVertexUntilItsRingHasNoSliver) {
  PushedVertex s;
  ASSERT_LT(ring_min_angle_degrees(s.r.mesh(), s.v), 25.0);  // below the 30-degree threshold
  RemeshContext ctx = s.r.context();
  EXPECT_TRUE(improve_ring_angles(ctx, s.v, 30.0 * M_PI / 180));
  EXPECT_GE(ring_min_angle_degrees(s.r.mesh(), s.v), 30.0);
  // Still on D (the plane z = 0), at its link point.
  EXPECT_EQ(s.r.mesh().point(s.v)[2], 0.0);
  EXPECT_LT((s.r.mesh().point(s.v) - lift(s.r.domain(), s.r.link(s.v))).norm(), 1e-12);
}

TEST(AngleSmoothing, LeavesTheVertexWhereNoPointReachesTheFloor) {
  PushedVertex s;
  const Vec3 before = s.r.mesh().point(s.v);
  RemeshContext ctx = s.r.context();
  EXPECT_FALSE(improve_ring_angles(ctx, s.v, 70.0 * M_PI / 180));  // no fan of 6 does that
  EXPECT_EQ(s.r.mesh().point(s.v), before);
}

TEST(AngleSmoothing, NeverMovesACornerOrABoundaryVertex) {
  PushedVertex s;
  RemeshContext ctx = s.r.context();
  EXPECT_FALSE(improve_ring_angles(ctx, VertexHandle(0), 0.0));  // a boundary corner of the grid
}

}  // namespace
}  // namespace dynremesh
