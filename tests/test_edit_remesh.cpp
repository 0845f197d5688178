// Approach 1 of thesis 4.4.5: remeshing the edited mesh repairs the triangles the edit stretched.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/edit_remesh.h"
#include "core/multires.h"
#include "core/quality.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

TEST(EditRemesh, RemeshAfterALargeLiftHasNoFoldOversAndGoodAngles) {
  const int n = 30;
  const Mesh m = test::grid(n, 1.0, [](double x, double y) {
    return 0.01 * std::sin(20 * x) * std::sin(20 * y);  // some detail to carry along
  });
  EditRegion region;
  for (auto v : m.vertices()) {
    const double d = std::hypot(m.point(v)[0] - 0.5, m.point(v)[1] - 0.5);
    if (d <= 0.4) region.roi.push_back(v.idx());
    if (d <= 0.08) region.handle.push_back(v.idx());
  }
  MultiresEdit edit(m, region);
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(2, 3) = 0.8;  // steep: the flank rises 0.8 over about 0.3
  Mesh edited = m;
  const std::vector<Vec3>& p = edit.edit(t);
  for (auto v : edited.vertices()) edited.set_point(v, p[v.idx()]);

  EditRemeshOptions options;
  options.target_edge = 1.0 / n;
  const Mesh remeshed = remesh_edited(edited, options);
  const QualityReport q = quality(edited, remeshed, options.target_edge);
  std::printf(
      "edit + remesh: min angle %.1f deg before, %.1f deg after, %zu fold-overs, "
      "Hausdorff %.2e of the diagonal\n",
      q.original.min_angle, q.result.min_angle, q.fold_overs, q.hausdorff / q.bbox_diagonal);
  EXPECT_LT(q.original.min_angle, 20.0);  // the edit did stretch triangles
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_GE(q.result.min_angle, 20.0);
  EXPECT_LT(q.hausdorff / q.bbox_diagonal, 0.01);
}

}  // namespace
}  // namespace dynremesh
