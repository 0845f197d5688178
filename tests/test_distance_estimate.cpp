// The sampled distance estimate (core/distance_estimate.h) against the full quality report.
#include <gtest/gtest.h>

#include <cmath>

#include "core/distance_estimate.h"
#include "core/quality.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

TEST(DistanceEstimate, IsZeroForTheSameSurface) {
  const Mesh d = test::sphere(3);
  const DistanceEstimate e = DistanceEstimator(d).estimate(d);
  EXPECT_LT(e.hausdorff, 1e-12);  // rounding of the closest-point computation
  EXPECT_EQ(e.result_samples, DistanceEstimateOptions{}.result_samples);
  EXPECT_GT(e.original_samples, 0u);
}

TEST(DistanceEstimate, ProbesAFixedSubsetOfTheOriginalsVerticesSharpestFirst) {
  Mesh d = test::sphere(6);  // more than 5 000 vertices
  ASSERT_GT(d.n_vertices(), 5000u);
  const VertexHandle spike(1234);
  const Vec3 tip = d.point(spike) * 1.2;
  d.set_point(spike, tip);
  const std::vector<Vec3> probes = probe_vertices(d, 5000);
  EXPECT_LE(probes.size(), 5000u);
  EXPECT_GE(probes.size(), 4000u);
  ASSERT_FALSE(probes.empty());
  EXPECT_EQ(probes.front(), tip);  // the sharpest vertex comes first
  EXPECT_EQ(probe_vertices(d, 5000), probes);
  EXPECT_EQ(probe_vertices(d, 100'000).size(), d.n_vertices());  // all of a small mesh
}

// A bump pushed out of a flat grid: both directions see it, and the estimate agrees with the full
// Hausdorff distance of quality() within 10 %.
TEST(DistanceEstimate, AgreesWithTheFullHausdorffOnABump) {
  const Mesh d = test::flat_grid(40);
  const Mesh m = test::grid(40, 1.0, [](double x, double y) {
    const double r2 = (x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5);
    return 0.05 * std::exp(-r2 / 0.01);
  });
  const DistanceEstimate e = DistanceEstimator(d).estimate(m);
  const QualityReport full = quality(d, m, std::nullopt);
  ASSERT_GT(full.hausdorff, 0.0);
  EXPECT_NEAR(e.hausdorff / full.hausdorff, 1.0, 0.1);
  EXPECT_NEAR(e.relative, e.hausdorff / full.bbox_diagonal, 1e-12);
  // Deterministic.
  EXPECT_EQ(DistanceEstimator(d).estimate(m).hausdorff, e.hausdorff);
}

}  // namespace
}  // namespace dynremesh
