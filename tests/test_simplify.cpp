// Simplification with the remesher (core/simplify.h, thesis 4.2): the face count within 5 % of
// the request and the topology kept on shared meshes (one with features), and the command's
// argument errors.
#include <gtest/gtest.h>

#include "core/feature_detection.h"
#include "core/io.h"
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
  SimplifyOptions o;
  o.faces = 300;
  const SimplifyResult a = simplify(input, o), b = simplify(input, o);
  ASSERT_EQ(a.mesh.n_vertices(), b.mesh.n_vertices());
  ASSERT_EQ(a.mesh.n_faces(), b.mesh.n_faces());
  std::size_t differ = 0;
  for (auto v : a.mesh.vertices())
    if (a.mesh.point(v) != b.mesh.point(VertexHandle(v.idx()))) ++differ;
  EXPECT_EQ(differ, 0u);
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
