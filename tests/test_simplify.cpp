// Simplification with the remesher (core/simplify.h, thesis 4.2): the face count within 5 % of
// the request and the topology kept on shared meshes (one with features), and the command's
// argument errors.
#include <gtest/gtest.h>

#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quadric_coarsen.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/simplify.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

void expect_simplified(const std::string& name, std::size_t faces) {
  Mesh input = load_mesh(test::shared_mesh(name)).mesh;
  SimplifyOptions o;
  o.faces = faces;
  o.skeleton = select_features(input, FeatureOptions{});
  const SimplifyResult r = simplify(input, o);
  EXPECT_TRUE(r.reached) << name;
  EXPECT_NEAR(double(r.faces), double(faces), 0.05 * double(faces)) << name;
  EXPECT_EQ(r.faces, r.mesh.n_faces());
  const TopologySummary a = topology_summary(input), b = topology_summary(r.mesh);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic) << name;
  EXPECT_EQ(a.boundary_loops, b.boundary_loops) << name;
  EXPECT_EQ(a.components, b.components) << name;
  test::expect_manifold(r.mesh, name);
}

}  // namespace

TEST(Simplify, EdgeForFacesInvertsTheArea) {
  // n equilateral triangles of edge L cover n * sqrt(3)/4 L^2.
  EXPECT_NEAR(edge_for_faces(100 * std::sqrt(3.0) / 4 * 4.0, 100), 2.0, 1e-12);
}

TEST(Simplify, KittenToTenPercent) { expect_simplified("kitten.off", 500); }

TEST(Simplify, FandiskWithSkeletonToFivePercent) { expect_simplified("fandisk.obj", 650); }

// The progressive coarsening (steps at L0 g, L0 g^2, ... before the rounds) with collapses
// relaxed only by the sweep: every vertex stays on D at its link point, the count and topology
// are kept, and the remesher gets its own collapse setting back.
TEST(Simplify, ProgressiveCoarseningKeepsTheLink) {
  const Mesh input = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams params;
  params.targets = EdgeTargets::from_length(edge_for_faces(surface_area(input), 250));
  Remesher r(input, params);
  SimplifyOptions o;
  o.order = SimplifyOrder::CoarseEps;
  o.faces = 250;
  const SimplifyResult res = simplify(r, o);
  EXPECT_GE(res.coarsening_steps, 2);
  EXPECT_TRUE(res.reached);
  EXPECT_NEAR(double(res.faces), 250.0, 0.05 * 250.0);
  EXPECT_TRUE(r.params().relax_after_collapse);
  test::expect_link_valid(r, "kitten, 250 faces");
  test::expect_manifold(res.mesh, "kitten, 250 faces");
  const TopologySummary a = topology_summary(input), b = topology_summary(res.mesh);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(a.components, b.components);
}

TEST(Simplify, SameInputSameOutput) {
  const Mesh input = load_mesh(test::shared_mesh("kitten.off")).mesh;
  for (SimplifyOrder order : {SimplifyOrder::Quadric, SimplifyOrder::CoarseEps}) {
    SimplifyOptions o;
    o.faces = 300;
    o.order = order;
    const SimplifyResult a = simplify(input, o), b = simplify(input, o);
    ASSERT_EQ(a.mesh.n_vertices(), b.mesh.n_vertices());
    ASSERT_EQ(a.mesh.n_faces(), b.mesh.n_faces());
    std::size_t differ = 0;
    for (auto v : a.mesh.vertices())
      if (a.mesh.point(v) != b.mesh.point(VertexHandle(v.idx()))) ++differ;
    EXPECT_EQ(differ, 0u);
  }
}

TEST(Simplify, BadArgumentsExitTwo) {
  const std::string in = test::shared_mesh("kitten.off"), out = "/tmp/simplify_bad.off";
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out).first, 2);
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out + " --faces 100 --target-edge 1").first, 2);
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out + " --faces 2").first, 2);
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out + " --faces abc").first, 2);
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out + " --target-edge -1").first, 2);
  EXPECT_EQ(test::run_cli("simplify /nonexistent.off " + out + " --faces 100").first, 2);
  SimplifyOptions none;
  EXPECT_NE(test::error_of([&] { simplify(test::flat_grid(2), none); }), "");
}

TEST(Simplify, CommandWritesTheRequestedCount) {
  const std::string in = test::shared_mesh("kitten.off"), out = "/tmp/simplify_kitten.off";
  auto [code, output] = test::run_cli("simplify " + in + " " + out + " --faces 1000");
  ASSERT_EQ(code, 0) << output;
  const Mesh m = load_mesh(out).mesh;
  EXPECT_NEAR(double(m.n_faces()), 1000.0, 50.0);
}

// The quadric order (core/quadric_coarsen.h) on a scan and on a CAD part with its skeleton: the
// count within 5 %, the topology, a 2-manifold, every vertex on D at its link point (half-edge
// collapses keep the surviving vertex, the polish moves through the link), the skeleton's
// corners kept, and the same result twice.
namespace {

struct QuadricRun {
  Mesh mesh;
  std::size_t faces;
};

QuadricRun simplify_quadric_checked(const std::string& name, std::size_t faces, bool features) {
  const Mesh input = load_mesh(test::shared_mesh(name)).mesh;
  RemeshParams params;
  params.targets = EdgeTargets::from_length(edge_for_faces(surface_area(input), faces));
  if (features) params.skeleton = select_features(input, FeatureOptions{});
  Remesher r(input, params);
  const std::size_t corners_before = r.skeleton().num_corners();
  SimplifyOptions o;
  o.order = SimplifyOrder::Quadric;
  o.faces = faces;
  const SimplifyResult res = simplify(r, o);
  const std::string where = name + ", quadric, " + std::to_string(faces) + " faces";
  EXPECT_TRUE(res.reached) << where;
  EXPECT_NEAR(double(res.faces), double(faces), 0.05 * double(faces)) << where;
  EXPECT_EQ(res.faces, res.mesh.n_faces()) << where;
  test::expect_link_valid(r, where);
  test::expect_manifold(res.mesh, where);
  const TopologySummary a = topology_summary(input), b = topology_summary(res.mesh);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic) << where;
  EXPECT_EQ(a.boundary_loops, b.boundary_loops) << where;
  EXPECT_EQ(a.components, b.components) << where;
  EXPECT_EQ(r.skeleton().num_corners(), corners_before) << where << ": corners are never removed";
  return {res.mesh, res.faces};
}

void expect_identical(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  std::size_t differ = 0;
  for (auto v : a.vertices())
    if (a.point(v) != b.point(VertexHandle(v.idx()))) ++differ;
  for (auto f : a.faces()) {
    auto i = a.fv_range(f).begin();
    auto j = b.fv_range(FaceHandle(f.idx())).begin();
    for (int k = 0; k < 3; ++k, ++i, ++j)
      if ((*i).idx() != (*j).idx()) ++differ;
  }
  EXPECT_EQ(differ, 0u);
}

}  // namespace

TEST(SimplifyQuadric, KittenKeepsCountTopologyAndLink) {
  const QuadricRun a = simplify_quadric_checked("kitten.off", 300, false);
  const QuadricRun b = simplify_quadric_checked("kitten.off", 300, false);
  expect_identical(a.mesh, b.mesh);
}

TEST(SimplifyQuadric, FandiskWithSkeletonKeepsCountTopologyAndLink) {
  simplify_quadric_checked("fandisk.obj", 650, true);
}

// A mesh with a boundary (D's boundary is a bone: boundary vertices slide only along it).
TEST(SimplifyQuadric, BoundaryLoopsKept) {
  const Mesh input = test::flat_grid(20);
  SimplifyOptions o;
  o.faces = 100;
  const SimplifyResult res = simplify(input, o);
  EXPECT_NEAR(double(res.faces), 100.0, 5.0);
  const TopologySummary a = topology_summary(input), b = topology_summary(res.mesh);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  test::expect_manifold(res.mesh, "grid, quadric");
}

TEST(SimplifyQuadric, OrderNamesParse) {
  EXPECT_EQ(parse_simplify_order("quadric"), SimplifyOrder::Quadric);
  EXPECT_EQ(parse_simplify_order("coarse-eps"), SimplifyOrder::CoarseEps);
  EXPECT_NE(test::error_of([] { parse_simplify_order("greedy"); }), "");
  const std::string in = test::shared_mesh("kitten.off"), out = "/tmp/simplify_order.off";
  EXPECT_EQ(test::run_cli("simplify " + in + " " + out + " --faces 100 --order greedy").first, 2);
  auto [code, output] =
      test::run_cli("simplify " + in + " " + out + " --faces 400 --order coarse-eps");
  ASSERT_EQ(code, 0) << output;
  EXPECT_NEAR(double(load_mesh(out).mesh.n_faces()), 400.0, 20.0);
}

// --target-edge with the quadric order aims at the count of equilateral triangles of that edge.
TEST(SimplifyQuadric, TargetEdgeGivesTheEquilateralCount) {
  const Mesh input = load_mesh(test::shared_mesh("kitten.off")).mesh;
  SimplifyOptions o;
  o.target_edge = edge_for_faces(surface_area(input), 400);
  const SimplifyResult res = simplify(input, o);
  EXPECT_TRUE(res.reached);
  EXPECT_NEAR(double(res.faces), 400.0, 20.0);
  EXPECT_DOUBLE_EQ(res.target_edge, *o.target_edge);
}

// Coarsening with C(Delta) upkeep paused and measured once at the end leaves the same M and the
// same C(Delta) of every face as coarsening with the upkeep (whose merged sets the measurement
// replaces). Without the measurement the paused sets are stale: far fewer D faces than cover M.
TEST(SimplifyQuadric, PausedCoverageUpkeepGivesTheSameMeshAndCoverage) {
  const Mesh input = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams params;
  params.targets = EdgeTargets::from_length(edge_for_faces(surface_area(input), 300));
  QuadricCoarsenOptions qo;
  qo.faces = 300;
  Remesher kept(input, params), paused(input, params);
  quadric_coarsen(kept, qo);
  paused.pause_coverage();
  quadric_coarsen(paused, qo);
  const Mesh& m = paused.mesh();
  const CoverageStore& paused_sets = paused.context().coverage;
  const CoverageStore& kept_sets = kept.context().coverage;
  std::size_t stale = 0;
  for (auto f : m.faces()) stale += paused_sets.coverage(f).faces.size();
  kept.measure_all_coverage(2);
  paused.measure_all_coverage(2);
  expect_identical(kept.result(), paused.result());
  std::size_t measured = 0, differ = 0;
  for (auto f : m.faces()) {
    const Coverage& a = kept_sets.coverage(f);
    const Coverage& b = paused_sets.coverage(f);
    measured += b.faces.size();
    differ += a.area != b.area ||
              !std::equal(a.faces.begin(), a.faces.end(), b.faces.begin(), b.faces.end());
  }
  EXPECT_EQ(differ, 0u);
  EXPECT_LT(2 * stale, measured);
}
