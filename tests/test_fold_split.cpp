// Triangles of M that cannot follow D (fold_split.h): a rim or sheet of D thinner than the target
// edge L, bridged by one triangle of edge L with corners on both sides. Remeshed at L, such parts
// must end with no fold-over in the quality report's sense (a result face opposing the original
// face nearest its centroid), with the topology kept.
#include <gtest/gtest.h>

#include "core/domain.h"
#include "core/fold_split.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

struct Remeshed {
  Mesh result;
  QualityReport report;
};

Remeshed remesh(const Mesh& d, double target, int iterations) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(target);
  Remesher r(d, p);
  Remesher::RunOptions run;
  run.max_iterations = iterations;
  r.run(run);
  test::expect_link_valid(r, "after the run");
  test::expect_manifold(r.mesh(), "after the run");
  Mesh result = r.result();
  QualityReport report = quality(d, result, target);
  return {std::move(result), std::move(report)};
}

}  // namespace

// A closed disc 0.03 thick remeshed at L = 0.08: every triangle across its rim has corners on
// both faces, and the rim's D is finer than M (24 faces across the half-round rim's width per L).
TEST(FoldSplit, ThinDiscRimGetsNoFoldOvers) {
  const Mesh d = test::thin_disc(0.5, 0.03, 128, 20, 8);
  const Remeshed r = remesh(d, 0.08, 5);
  EXPECT_EQ(r.report.fold_overs, 0u);
  EXPECT_TRUE(r.report.topology_matches);
  EXPECT_EQ(r.report.result_topology.euler_characteristic, 2);
}

// The issue #3 benchmark setting on camelhead.off (lips about 0.004 thick where L is 0.012): 1.0 x
// the mean input edge, 5 iterations, features off.
TEST(FoldSplit, CamelheadLipsGetNoFoldOvers) {
  const LoadedMesh in = load_mesh(test::shared_mesh("camelhead.off"));
  const Remeshed r = remesh(in.mesh, Domain(in.mesh).mean_edge_length(), 5);
  EXPECT_EQ(r.report.fold_overs, 0u);
  EXPECT_TRUE(r.report.topology_matches);
  EXPECT_EQ(r.report.result_topology.boundary_loops, r.report.original_topology.boundary_loops);
}

// The same input gives the same output, bit for bit, where the pass splits.
TEST(FoldSplit, ThinDiscOutputIsDeterministic) {
  const Mesh d = test::thin_disc(0.5, 0.03, 128, 20, 8);
  EXPECT_EQ(write_mesh_to_memory(remesh(d, 0.08, 3).result, "off"),
            write_mesh_to_memory(remesh(d, 0.08, 3).result, "off"));
}

// The pass itself: M remeshed without it (RemeshParams::follow_thin_parts off, main's engine)
// keeps triangles across the disc's rim that cannot follow D; they are the report's fold-overs,
// and the pass splits them.
TEST(FoldSplit, PassSplitsTheTrianglesThatCannotFollowD) {
  const Mesh d = test::thin_disc(0.5, 0.03, 128, 20, 8);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.08);
  p.follow_thin_parts = false;
  Remesher r(d, p);
  for (int i = 0; i < 3; ++i) r.step();
  r.set_follow_thin_parts(true);
  RemeshContext ctx = r.context();
  auto unfollowing = [&] {
    std::size_t n = 0;
    for (auto f : r.mesh().faces())
      if (!r.mesh().status(f).deleted() && cannot_follow_domain(ctx, f)) ++n;
    return n;
  };
  const std::size_t before = unfollowing();
  EXPECT_GT(before, 0u);
  EXPECT_LE(before, quality(d, r.result(), 0.08).fold_overs);  // each one a report fold-over
  split_unfollowing_triangles(ctx);
  EXPECT_GT(ctx.counts.splits, 0u);
  EXPECT_LT(unfollowing(), before);
  test::expect_link_valid(r, "after the pass");
  test::expect_manifold(r.mesh(), "after the pass");
}

// D's nearest point after D moved: the tree built at the first question is refitted, and answers
// as a tree built afresh over the moved D does (kitten, every vertex moved by a twist).
TEST(DomainNearest, AnswersForDAsItIsAfterItMoved) {
  const LoadedMesh in = load_mesh(test::shared_mesh("kitten.off"));
  Domain d(in.mesh);
  DomainNearest nearest(d);
  const Vec3 q0 = d.point(0) + Vec3(0.01, 0.02, 0.03);
  EXPECT_TRUE(nearest.closest_point(q0).face.is_valid());  // builds the tree
  std::vector<int> vertices;
  std::vector<Vec3> positions;
  for (int v = 0; v < static_cast<int>(d.mesh().n_vertices()); ++v) {
    const Vec3& p = d.point(v);
    const double a = 0.3 * p[2];
    vertices.push_back(v);
    positions.emplace_back(std::cos(a) * p[0] - std::sin(a) * p[1],
                           std::sin(a) * p[0] + std::cos(a) * p[1], p[2] * 1.2);
  }
  ASSERT_FALSE(d.move_vertices(vertices, positions).empty());
  nearest.domain_moved();
  const AabbTree fresh(d.mesh());
  for (int v = 0; v < static_cast<int>(d.mesh().n_vertices()); v += 7) {
    const Vec3 q = d.point(v) * 1.05 + Vec3(0.003, -0.002, 0.001);
    EXPECT_NEAR(nearest.closest_point(q).sqr_distance, fresh.closest_point(q).sqr_distance, 1e-15)
        << "query near vertex " << v;
  }
}
