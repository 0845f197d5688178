// Feature fidelity (core/feature_fidelity.h): the samples on the original's own fold-overs are
// counted apart from those on its real creases.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/feature_fidelity.h"

namespace dynremesh {
namespace {

// A strip: the polyline `section` in the xz plane swept along y over [0, 1], each segment a quad
// of two triangles, oriented alike.
Mesh strip(const std::vector<std::pair<double, double>>& section) {
  Mesh m;
  std::vector<VertexHandle> front, back;
  for (const auto& [x, z] : section) {
    front.push_back(m.add_vertex(Vec3(x, 0, z)));
    back.push_back(m.add_vertex(Vec3(x, 1, z)));
  }
  for (std::size_t i = 0; i + 1 < section.size(); ++i) {
    m.add_face(front[i], front[i + 1], back[i + 1]);
    m.add_face(front[i], back[i + 1], back[i]);
  }
  return m;
}

// Forward over [0, 1], back over a 0.1-wide sliver lying on it, forward again to x = 2 and up a
// wall: a Z-fold (two fold edges, at x = 1 and x = 0.9) and one real 90-degree crease at x = 2.
Mesh z_folded_strip() { return strip({{0, 0}, {1, 0}, {0.9, 0.001}, {2, 0}, {2, 1}}); }

TEST(FeatureFidelity, TheSliverOfAZFoldIsAFoldFaceAndTheWallIsNot) {
  const Mesh d = z_folded_strip();
  const std::vector<bool> folds = fold_faces(d);
  ASSERT_EQ(folds.size(), 8u);
  // Faces 2 and 3 are the sliver's two triangles: one borders the fold at x = 1, one at 0.9.
  EXPECT_EQ(folds, (std::vector<bool>{false, false, true, true, false, false, false, false}));
  // A 90-degree crease, or a fin folded to 160 degrees, is no fold.
  EXPECT_EQ(std::count(folds.begin(), folds.end(), true), 2);
  const Mesh fin = strip({{0, 0}, {1, 0}, {0.06, 0.34}});  // about 160 degrees at x = 1
  const std::vector<bool> none = fold_faces(fin);
  EXPECT_EQ(std::count(none.begin(), none.end(), true), 0);
}

TEST(FeatureFidelity, SamplesOnFoldsAreCountedApartFromRealCreases) {
  const Mesh d = z_folded_strip();
  // What a fold-free remesh keeps: the plane from 0 to 2 and the wall, crease at x = 2.
  const Mesh healed = strip({{0, 0}, {2, 0}, {2, 1}});
  const double diagonal = std::sqrt(6.0);
  const FeatureFidelity f = feature_fidelity(d, healed, 40.0, diagonal);
  EXPECT_EQ(f.original_feature_edges, 3u);  // the two fold lines and the crease
  EXPECT_EQ(f.fold_faces, 2u);
  ASSERT_GT(f.samples, 0u);
  // Each unit line gives ceil(1 / (diagonal / 1000)) samples; two of the three are folds.
  EXPECT_EQ(f.fold_samples, 2 * f.samples / 3);
  EXPECT_EQ(f.missed, f.fold_samples);  // the healed strip has no crease at either fold
  EXPECT_EQ(f.fold_missed, f.fold_samples);
  EXPECT_NEAR(f.percent_missed, 100.0 * 2 / 3, 1e-9);
  EXPECT_EQ(f.percent_missed_off_folds, 0.0);

  // A result that loses the real crease too is missed off the folds as well.
  const Mesh flat = strip({{0, 0}, {2, 0}, {2.5, 0}});
  const FeatureFidelity g = feature_fidelity(d, flat, 40.0, diagonal);
  EXPECT_EQ(g.missed, g.samples);
  EXPECT_EQ(g.percent_missed_off_folds, 100.0);
}

// Every point turned by the same rotation (a generic axis: the crease runs diagonally through
// the grid of cells the fidelity search uses).
Mesh rotated(Mesh m) {
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (auto v : m.vertices()) {
    const Vec3 p = m.point(v);
    const Eigen::Vector3d q = r * Eigen::Vector3d(p[0], p[1], p[2]);
    m.set_point(v, Vec3(q[0], q[1], q[2]));
  }
  return m;
}

TEST(FeatureFidelity, ALongCreaseIsFoundExactlyUpToTheTolerance) {
  // The result's crease is one edge ~200 search cells long, moved off the original's by just
  // under, then just over, the tolerance (1/1000 of the diagonal): every sample is found, then
  // every sample is missed, and the distance is the offset.
  const Mesh d = rotated(strip({{0, 0}, {2, 0}, {2, 1}}));
  const double diagonal = std::sqrt(6.0), tolerance = diagonal / 1000;
  for (double factor : {0.95, 1.05}) {
    const double dx = factor * tolerance;
    const Mesh moved = rotated(strip({{dx, 0}, {2 + dx, 0}, {2 + dx, 1}}));
    const FeatureFidelity f = feature_fidelity(d, moved, 40.0, diagonal);
    ASSERT_EQ(f.original_feature_edges, 1u);
    ASSERT_GT(f.samples, 400u);
    EXPECT_EQ(f.missed, factor < 1 ? 0u : f.samples) << "offset " << factor << " x tolerance";
    ASSERT_TRUE(f.max_distance.has_value());
    EXPECT_NEAR(*f.max_distance, dx, 1e-9);
  }
}

}  // namespace
}  // namespace dynremesh
