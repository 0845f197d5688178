// Creases measured at a scale (core/crease_scale.h) and the automatic skeleton of a coarse result:
// a designed crease stays sharp at any radius below its faces' size, a one-ring noise ridge does
// not.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/crease_scale.h"
#include "core/feature_detection.h"
#include "test_mesh_fixtures.h"

namespace dynremesh {
namespace {

// A 1 x 1 plate with a ridge one grid step (0.025) wide on each side along x = 0.5, 0.02 high: the
// ridge line's dihedral angle is 77 degrees, its feet 39 (below the 40-degree feature angle).
Mesh ridged_plate() {
  return test::grid(40, 1.0,
                    [](double x, double) { return std::abs(x - 0.5) < 1e-9 ? 0.02 : 0.0; });
}

std::vector<EdgeHandle> sharp_edges(const Mesh& m, double angle) {
  std::vector<EdgeHandle> out;
  for (auto e : m.edges())
    if (dihedral_angle_degrees(m, e) > angle) out.push_back(e);
  return out;
}

TEST(CreaseScale, ACubesCreasesKeepTheirRightAngleAtAFifthOfTheSide) {
  const Mesh cube = test::cube(10);
  const auto creases = sharp_edges(cube, 40);
  ASSERT_EQ(creases.size(), 120u);
  for (auto e : creases) {
    const double a = crease_angle_at_scale(cube, e, 0.2);
    // Away from the corners exactly 90; within 0.2 of a corner the third side tilts the sums.
    EXPECT_GT(a, 60.0) << "edge " << e.idx();
    EXPECT_LE(a, 90.0 + 1e-9) << "edge " << e.idx();
  }
  EXPECT_NEAR(crease_angle_at_scale(cube, creases[creases.size() / 2], 1e-6), 90.0, 1e-9);
}

TEST(CreaseScale, ANoiseRidgeIsSharpOverOneRingAndFlatAtAQuarterOfThePlate) {
  const Mesh plate = ridged_plate();
  const auto ridge = sharp_edges(plate, 40);
  ASSERT_EQ(ridge.size(), 40u);
  for (auto e : ridge) {
    EXPECT_GT(crease_angle_at_scale(plate, e, 0.01), 70.0);  // the two ridge faces alone
    EXPECT_LT(crease_angle_at_scale(plate, e, 0.25), 20.0);
  }
}

TEST(CreaseScale, TheSkeletonOfACoarseResultDropsTheRidgeAndKeepsTheCube) {
  EXPECT_EQ(detect_features(ridged_plate(), 40).bone_edges.size(), 40u);
  // The ridge is 1 long, so the length rule alone would keep it at min_length 0.5.
  EXPECT_TRUE(detect_features(ridged_plate(), 40, kDefaultMinSpurEdges, 0.5).bone_edges.empty());
  EXPECT_EQ(detect_features(test::cube(10), 40, kDefaultMinSpurEdges, 0.4).bone_edges.size(), 120u);
}

}  // namespace
}  // namespace dynremesh
