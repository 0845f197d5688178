// The dynamic remesher (thesis Chapter 3): invariants after every step on real meshes, topology
// preservation, convergence, determinism, coarse-to-fine remeshing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/bone_slide.h"
#include "core/domain.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;
using dynremesh::test::expect_link_valid;
using dynremesh::test::expect_manifold;

namespace {

RemeshParams params_for(const Mesh& d, double factor) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(factor * Domain(d).mean_edge_length());
  return p;
}

}  // namespace

TEST(Remesher, IdentityLinkAtStart) {
  Mesh d = test::sphere(2);
  Remesher r(d, params_for(d, 1.0));
  expect_link_valid(r, "start");
  EXPECT_EQ(r.num_vertices(), d.n_vertices());
}

TEST(Remesher, StepReportsExactChanges) {
  Mesh d = test::sphere(3);
  Remesher r(d, params_for(d, 0.5));  // finer: many splits
  const std::size_t v0 = r.num_vertices(), f0 = r.num_faces();
  ChangeSet cs = r.step();
  EXPECT_GT(cs.counts.splits, 0u);
  EXPECT_EQ(cs.num_vertices, r.num_vertices());
  EXPECT_EQ(cs.num_faces, r.num_faces());
  // Net vertex count change = added - removed.
  EXPECT_EQ(
      static_cast<long>(r.num_vertices()) - static_cast<long>(v0),
      static_cast<long>(cs.vertices_added.size()) - static_cast<long>(cs.vertices_removed.size()));
  for (int v : cs.vertices_added) EXPECT_FALSE(r.mesh().status(VertexHandle(v)).deleted());
  for (int f : cs.faces_added) EXPECT_FALSE(r.mesh().status(FaceHandle(f)).deleted());
  for (int f : cs.faces_removed) EXPECT_TRUE(r.mesh().status(FaceHandle(f)).deleted());
  (void)f0;
}

TEST(Remesher, SphereConverges) {
  Mesh d = test::sphere(3);
  RemeshParams p = params_for(d, 1.5);
  Remesher r(d, p);
  Remesher::RunOptions run;
  run.max_iterations = 60;
  run.until_converged = true;
  const int done = r.run(run);
  EXPECT_TRUE(r.converged()) << "not converged after " << done << " iterations";
  expect_link_valid(r, "converged sphere");
}

TEST(Remesher, DeterministicOutput) {
  Mesh d = test::grid(12, 1.0, [](double x, double y) { return 0.2 * std::sin(4 * x) * y; });
  auto run_once = [&] {
    Remesher r(d, params_for(d, 0.7));
    Remesher::RunOptions run;
    run.max_iterations = 4;
    r.run(run);
    return write_mesh_to_memory(r.result(), "off");
  };
  EXPECT_EQ(run_once(), run_once());
}

TEST(Remesher, RejectsInvalidBand) {
  Mesh d = test::sphere(1);
  RemeshParams p;
  p.targets = EdgeTargets::from_band(1.0, 1.5);  // eps_max <= 2 eps_min
  EXPECT_THROW(Remesher(d, p), InputError);
}

TEST(Remesher, GivenM0WithLink) {
  // M0 = a coarser copy: the octahedron's vertices are vertices of the subdivided sphere.
  Mesh d = test::sphere(3);
  Mesh m0 = test::sphere(0);
  Domain dom(d);
  std::vector<LinkPoint> link;
  for (auto v : m0.vertices()) {
    // The first six vertices of the subdivided sphere are the octahedron's.
    link.push_back(link_of_domain_vertex(dom, v.idx()));
  }
  Remesher r(d, m0, link, params_for(d, 1.0));
  expect_link_valid(r, "M0");
  for (int i = 0; i < 5; ++i) {
    r.step();
    expect_link_valid(r, "M0 step " + std::to_string(i));
  }
  EXPECT_GT(r.num_faces(), 8u);
  std::vector<LinkPoint> bad = link;
  bad[0].bary = Vec3(0.7, 0.7, -0.4);
  EXPECT_THROW(Remesher(d, m0, bad, params_for(d, 1.0)), InputError);
}

// Every shared mesh: link valid and M 2-manifold after every step; topology preserved.
class SharedMeshRemesh : public ::testing::TestWithParam<std::string> {};

TEST_P(SharedMeshRemesh, InvariantsHoldAfterEveryStep) {
  LoadedMesh in = load_mesh(test::shared_mesh(GetParam()));
  Mesh original = in.mesh;
  Remesher r(in.mesh, params_for(original, 1.0));
  for (int i = 0; i < 3; ++i) {
    const ChangeSet cs = r.step();
    const std::string where = GetParam() + " step " + std::to_string(i + 1);
    expect_link_valid(r, where);
    expect_manifold(r.mesh(), where);
    // The kept counts (ElementCounts) against a walk over M's live elements.
    std::size_t vertices = 0, faces = 0;
    for (auto v : r.mesh().vertices()) (void)v, ++vertices;
    for (auto f : r.mesh().faces()) (void)f, ++faces;
    EXPECT_EQ(r.num_vertices(), vertices) << where;
    EXPECT_EQ(r.num_faces(), faces) << where;
    EXPECT_EQ(cs.num_vertices, vertices) << where;
    EXPECT_EQ(cs.num_faces, faces) << where;
  }
  const Mesh result = r.result();
  const TopologySummary a = topology_summary(original), b = topology_summary(result);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
  EXPECT_EQ(a.components, b.components);
}

INSTANTIATE_TEST_SUITE_P(Meshes, SharedMeshRemesh,
                         ::testing::Values("fandisk.obj", "joint.off", "block.obj", "bunny.off",
                                           "tweety.off", "camelhead.off", "beetle.off",
                                           "fertility.off", "kitten.off", "igea.obj"),
                         [](const auto& info) {
                           std::string n = info.param;
                           return n.substr(0, n.find('.'));
                         });

TEST(Remesher, CoarseDomainFineRemesh) {
  // Only a link-based method refines far below D's resolution without projection artifacts:
  // every new vertex still lies exactly on D, and the fine M stays within D's faceting.
  Mesh coarse = test::sphere(1);  // 32 flat facets
  Remesher r(coarse, params_for(coarse, 0.25));
  for (int i = 0; i < 4; ++i) r.step();
  expect_link_valid(r, "sphere fine");
  expect_manifold(r.mesh(), "sphere fine");
  EXPECT_GT(r.num_faces(), 8 * coarse.n_faces());
  QualityReport q = quality(coarse, r.result(), std::nullopt);
  // M's vertices lie on D exactly (checked above); its triangles cut D's creases by less than
  // half an edge.
  EXPECT_LT(q.hausdorff, 0.5 * r.params().targets.target());
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_TRUE(q.topology_matches);
}

TEST(Remesher, CoarseCadDomainFineRemesh) {
  // block.obj at a quarter of its mean edge: features are off here (the skeleton is a separate
  // module), so creases are cut, but the link and the topology must hold.
  LoadedMesh in = load_mesh(test::shared_mesh("block.obj"));
  Mesh original = in.mesh;
  Remesher r(in.mesh, params_for(original, 0.25));
  for (int i = 0; i < 3; ++i) r.step();
  expect_link_valid(r, "block fine");
  EXPECT_GT(r.num_faces(), 8 * original.n_faces());
  EXPECT_TRUE(quality(original, r.result(), std::nullopt).topology_matches);
}

TEST(Remesher, NoMoveMergesTwoVerticesOnACadPartWithItsSkeleton) {
  // block.obj with its automatic skeleton, at its mean edge: D has pairs of bone paths a tenth of
  // an edge apart, and M's faces between two bone vertices lie flat along them. Relaxation there
  // once slid one bone vertex onto its neighbour (a zero-length edge, two zero-area faces in the
  // result, at the fifth step); only collapses may merge vertices.
  LoadedMesh in = load_mesh(test::shared_mesh("block.obj"));
  RemeshParams p = params_for(in.mesh, 1.0);
  p.skeleton = select_features(in.mesh, FeatureOptions{});
  Remesher r(std::move(in.mesh), p);
  const double apart = 1e-9 * r.domain().bbox_diagonal();
  for (int i = 1; i <= 6; ++i) {
    r.step();
    const Mesh& m = r.mesh();
    std::size_t short_edges = 0;
    for (auto e : m.edges())
      if (!m.status(e).deleted() && m.calc_edge_length(e) <= apart) ++short_edges;
    EXPECT_EQ(short_edges, 0u) << "step " << i;
  }
  expect_link_valid(r, "block with skeleton");
  EXPECT_EQ(quality(r.domain().mesh(), r.result(), std::nullopt).result.degenerate_faces, 0u);
}

TEST(Remesher, ACadPartWithNarrowBevelsGetsNoSliversAndNoFoldsNextToItsFeatures) {
  // block.obj rounds its edges with bevels 0.002 wide (two 45-degree creases where the part has
  // one 90-degree edge) and has slivers of its own along creases; with the skeleton cleaned
  // (feature_detection.h: sliver detours, twin creases) M needs no sliver to follow it. Before:
  // a 0.08 degree triangle, 2.3 % of the triangles below 30 degrees, one fold-over.
  LoadedMesh in = load_mesh(test::shared_mesh("block.obj"));
  const Mesh original = in.mesh;
  RemeshParams p = params_for(in.mesh, 1.0);
  p.skeleton = select_features(in.mesh, FeatureOptions{});
  Remesher r(std::move(in.mesh), p);
  for (int i = 0; i < 5; ++i) r.step();
  const QualityReport q = quality(original, r.result(), p.targets.target());
  EXPECT_GE(q.result.min_angle, 20.0);
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_TRUE(q.topology_matches);
}

TEST(Remesher, BoneEdgesFollowCurvedCreasesWithinTheChordTolerance) {
  // block.obj's holes have circular rims (radius ~3 at L ~1.5): a bone edge of the band's length
  // would leave the crease by ~0.09 (6 % of L); split, none is farther than 3 % of L.
  LoadedMesh in = load_mesh(test::shared_mesh("block.obj"));
  RemeshParams p = params_for(in.mesh, 1.0);
  p.skeleton = select_features(in.mesh, FeatureOptions{});
  Remesher r(std::move(in.mesh), p);
  for (int i = 0; i < 5; ++i) r.step();
  const Mesh& m = r.mesh();
  const double tol = 0.03 * p.targets.target(), floor = p.targets.eps_min;
  std::size_t bones = 0, far = 0;
  double worst = 0;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || !r.skeleton().is_bone(e) || m.is_boundary(e)) continue;
    ++bones;
    const auto h = m.halfedge_handle(e, 0);
    const auto dev =
        bone_chord_deviation(r.domain(), r.domain_skeleton(), r.link(m.from_vertex_handle(h)),
                             r.link(m.to_vertex_handle(h)));
    ASSERT_TRUE(dev.has_value());
    worst = std::max(worst, *dev);
    if (*dev > tol && m.calc_edge_length(e) > floor) ++far;  // shorter ones may not split
  }
  EXPECT_GT(bones, 300u);
  EXPECT_EQ(far, 0u) << "worst deviation " << worst << " (tolerance " << tol << ")";
}

TEST(Remesher, CancelStopsBetweenIterations) {
  Mesh d = test::sphere(2);
  Remesher r(d, params_for(d, 1.0));
  std::atomic<bool> cancel{false};
  Remesher::RunOptions run;
  run.max_iterations = 10;
  run.cancel = &cancel;
  run.progress = [&](const ChangeSet& cs) {
    if (cs.iteration == 2) cancel = true;
  };
  EXPECT_EQ(r.run(run), 2);
  EXPECT_EQ(r.iteration(), 2);
}

TEST(RemeshCli, WritesResultAndStatsAndRefusesBadInput) {
  const std::string dir = ::testing::TempDir();
  const std::string in = dir + "/cli_sample.off", out = dir + "/cli_out.off",
                    stats = dir + "/cli_stats.json";
  ASSERT_EQ(test::run_cli("sample " + in).first, 0);
  auto [code, output] = test::run_cli("remesh " + in + " " + out +
                                      " --target-edge 0.5 --iterations 3 --stats " + stats);
  ASSERT_EQ(code, 0) << output;
  const LoadedMesh result = load_mesh(out);
  EXPECT_GT(result.mesh.n_faces(), 56u);
  std::ifstream s(stats);
  const auto j = nlohmann::json::parse(s);
  EXPECT_EQ(j["remesh"]["iterations"], 3);
  EXPECT_TRUE(j["topology"]["match"]);
  // Bad band, no target, a defective file: exit 2 with a message naming the problem.
  auto band = test::run_cli("remesh " + in + " " + out + " --eps-min 1 --eps-max 1.5");
  EXPECT_EQ(band.first, 2);
  EXPECT_NE(band.second.find("eps_max must exceed 2*eps_min"), std::string::npos);
  EXPECT_EQ(test::run_cli("remesh " + in + " " + out).first, 2);
  const std::string bad = dir + "/cli_nan.off";
  std::ofstream(bad) << "OFF\n3 1 0\n0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n";
  auto nan = test::run_cli("remesh " + bad + " " + out + " --target-edge 1");
  EXPECT_EQ(nan.first, 2);
  EXPECT_NE(nan.second.find("NaN"), std::string::npos);
}

namespace {
// Records every split (its new vertex, the ends of its edge, the step) and counts the collapses
// that merged a vertex split off in the same step or the one before with an end of its edge.
struct RecentSplitRecorder : InfoBase {
  struct Made {
    int step;
    VertexHandle a, b;
  };
  std::map<int, Made> made;  // by new vertex id
  int step = 0;
  std::size_t splits = 0, collapses = 0, undone = 0;
  void post_split(const OpData& d) override {
    ++splits;
    made[d.new_vertex.idx()] = {step, d.quad[0], d.quad[1]};
    just_made_ = d.new_vertex;
  }
  bool pre_collapse(const OpData& d) override {
    from_ = d.quad[0];
    to_ = d.quad[1];
    return true;
  }
  void post_collapse(const OpData&) override {
    ++collapses;
    // A split whose vertex could not leave its parent is undone at once (split_at_parent): that
    // is the split taking itself back, not a collapse of the pass.
    const bool own_undo = from_ == just_made_;
    just_made_ = VertexHandle();
    if (own_undo) return;
    auto undoes = [&](VertexHandle created, VertexHandle end) {
      const auto it = made.find(created.idx());
      return it != made.end() && it->second.step >= step - 1 &&
             (it->second.a == end || it->second.b == end);
    };
    if (undoes(from_, to_) || undoes(to_, from_)) ++undone;
  }
  void post_move(const OpData&) override { just_made_ = VertexHandle(); }
  void post_flip(const OpData&) override { just_made_ = VertexHandle(); }

 private:
  VertexHandle from_, to_, just_made_;
};
}  // namespace

// DCM (thesis 3.2) keeps eps_max > 2 eps_min so that the halves of a split edge are not
// collapsed again, but the halves meet that only at the midpoint: the split vertex is relaxed
// into place, and may come closer than eps_min to an end. In active-set sessions on bunny
// collapsing the two undid the split in the same step (the same two edges split and collapsed back
// in every step, for ever), or, with the sweep in parts, over two steps (the new vertex merged
// with an end of its edge in the next step, split again in the one after). So in a restricted
// step no collapse merges a vertex split off in this step or the one before with an end of its
// edge.
TEST(Remesher, NoCollapseUndoesARecentSplit) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const double mean = Domain(d).mean_edge_length();
  Remesher r(d, params_for(d, 1.0));
  for (int it = 0; it < 2; ++it) r.step();
  // Restricted steps that split and collapse plenty side by side: a focus (a ball of D) remeshed
  // at a finer target.
  const Vec3 center = d.point(VertexHandle(0));
  std::vector<int> ball;
  for (auto f : d.faces())
    if ((d.calc_face_centroid(f) - center).norm() < 12 * mean) ball.push_back(f.idx());
  r.focus_on(ball);
  r.set_targets(EdgeTargets::from_length(0.6 * mean));
  RecentSplitRecorder rec;
  r.hub().register_callee(&rec);
  for (int it = 1; it <= 6; ++it) {
    rec.step = it;
    const ChangeSet cs = r.step();
    EXPECT_LT(cs.counts.active_vertices, r.num_vertices()) << "iteration " << it;
    EXPECT_EQ(rec.undone, 0u) << "iteration " << it;
    rec.undone = 0;
  }
  r.hub().unregister_callee(&rec);
  EXPECT_GT(rec.splits, 100u);  // the steps split and collapsed plenty next to each other
  EXPECT_GT(rec.collapses, 10u);
  expect_manifold(r.mesh(), "kitten after the focused steps");
}
