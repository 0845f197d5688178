// The active set's probe (ActiveSetParams::probe, core/active_set.h): the whole-mesh check when
// the set runs empty asks only the vertices whose 1-ring changed since they were last asked, and
// that gives bit for bit what asking every vertex gives; convergence is declared only by a step
// that relaxed all of M and was clean, as a full step's check demands.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>
#include <vector>

#include "core/domain.h"
#include "core/io.h"
#include "core/relaxation.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

RemeshParams probe_params(const Mesh& d, double factor) {
  RemeshParams p = test::active_set_params(d, factor);
  p.active_set.probe = true;
  return p;
}

// Is step cs a full step that a full step's check calls clean?
bool clean_full_step(const Remesher& r, const ChangeSet& cs) {
  return cs.counts.active_vertices == cs.num_vertices && !cs.topology_changed() &&
         cs.max_relaxation <= r.params().convergence_tolerance * r.params().targets.target();
}

// Kitten at its mean edge, two sessions stepped side by side (60 steps, a region edit at step
// 25; test::step_side_by_side): one with the probe's defaults, one with `reference` changing the
// one setting a test compares. `compare` sees every step of both.
template <typename Reference, typename Compare>
void kitten_probe_side_by_side(Reference reference, Compare compare) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p = probe_params(d, 1.0);
  Remesher probing(d, p);
  reference(p.active_set);
  Remesher other(d, p);
  test::step_side_by_side(probing, other, 60, 25, compare);
}

}  // namespace

// kitten at its mean edge: the checks find work again and again (the set grows back after each),
// with an edit (a region) halfway. Reusing the answers of unchanged rings asks far fewer
// vertices and changes nothing.
TEST(ActiveSetProbe, ReusedAnswersEqualAskingEveryVertex) {
  std::size_t asked_reusing = 0, asked_all = 0, probes = 0;
  kitten_probe_side_by_side([](ActiveSetParams& asking_all) { asking_all.probe_reuse = false; },
                            [&](int it, const ChangeSet& a, const ChangeSet& b) {
                              EXPECT_EQ(a.counts.active_vertices, b.counts.active_vertices)
                                  << "iteration " << it;
                              EXPECT_EQ(a.counts.flips + a.counts.splits + a.counts.collapses,
                                        b.counts.flips + b.counts.splits + b.counts.collapses)
                                  << "iteration " << it;
                              EXPECT_EQ(a.vertices_moved, b.vertices_moved) << "iteration " << it;
                              asked_reusing += a.counts.probed_vertices;
                              asked_all += b.counts.probed_vertices;
                              probes += b.counts.probed_vertices > 0;
                            });
  EXPECT_GE(probes, 3u);                // several probes were compared
  EXPECT_LT(asked_reusing, asked_all);  // and the reuse saved asking
  EXPECT_GT(asked_reusing, 0u);
}

// The probe's DCM passes visit only where M changed since DCM last passed over all of it
// (active_set.h). On kitten, with a region edit halfway, that does what passes over all of M do,
// step for step (a cascade of operations past the visited rings could differ; none here).
TEST(ActiveSetProbe, PassesWhereMChangedDoWhatWholePassesDo) {
  std::size_t probes = 0, operations = 0;
  kitten_probe_side_by_side(
      [](ActiveSetParams& whole) { whole.probe_passes_where_changed = false; },
      [&](int it, const ChangeSet& a, const ChangeSet& b) {
        EXPECT_EQ(a.counts.splits, b.counts.splits) << "iteration " << it;
        EXPECT_EQ(a.counts.collapses, b.counts.collapses) << "iteration " << it;
        EXPECT_EQ(a.counts.flips, b.counts.flips) << "iteration " << it;
        if (b.counts.probed_vertices == 0) return;
        ++probes;
        operations += b.counts.splits + b.counts.collapses + b.counts.flips;
      });
  EXPECT_GE(probes, 3u);      // several probes were compared
  EXPECT_GT(operations, 0u);  // and their passes found work
}

// Sessions on bunny went split, flips, collapse, ... on one edge every three steps for ever: the
// edge rests 2 % over eps_max and its split's new vertex relaxes to within eps_min of an end
// (RemeshContext::undone_splits). A split undone once is not made again from the same place, so
// no edge is split over and over where it was before (splits counted at one place: both ends
// within 5 % of the target edge of where they were).
struct SplitPlaces : InfoBase {
  const Mesh* mesh = nullptr;
  double tolerance = 0;
  std::vector<std::array<Vec3, 2>> places;
  std::vector<int> count;
  bool pre_split(const OpData& d) override {
    const Vec3 &a = mesh->point(d.quad[0]), &b = mesh->point(d.quad[1]);
    auto near = [this](const Vec3& p, const Vec3& q) { return (p - q).norm() <= tolerance; };
    for (std::size_t i = 0; i < places.size(); ++i)
      if ((near(places[i][0], a) && near(places[i][1], b)) ||
          (near(places[i][0], b) && near(places[i][1], a))) {
        ++count[i];
        return true;
      }
    places.push_back({a, b});
    count.push_back(1);
    return true;
  }
};

TEST(ActiveSetProbe, NoEdgeIsSplitOverAndOverAtOnePlace) {
  const Mesh d = load_mesh(test::shared_mesh("bunny.off")).mesh;
  RemeshParams p = probe_params(d, 0.835);  // the service benchmark's session
  p.active_set.full_iterations = 3;
  p.relax_parts = 2;
  Remesher r(d, p);
  SplitPlaces splits;
  splits.mesh = &r.mesh();
  splits.tolerance = 0.05 * p.targets.target();
  for (int it = 1; it <= 300; ++it) {
    if (it == 4) r.hub().register_callee(&splits);  // after the full steps
    r.step();
  }
  r.hub().unregister_callee(&splits);
  const auto most = std::max_element(splits.count.begin(), splits.count.end());
  ASSERT_NE(most, splits.count.end());
  // A place sees a few splits while M around it settles (at most 4 here); the cycle split its
  // edge 19 times in the 40 steps after it formed.
  EXPECT_LE(*most, 5) << "an edge split " << *most << " times at one place";
  test::expect_manifold(r.mesh(), "bunny after 300 session steps");
}

// Convergence: on the shared meshes neither a probing nor a full-step check converges within
// 300 steps at the default tolerance (block, fertility, kitten, tweety at 1-4x their mean edge:
// DCM keeps changing something), so the subdivided sphere, which does. Every step that declares
// convergence relaxed all of M and was clean by a full step's own test (the probe never declares
// it: when it seeds nothing its step relaxes all of M, and that full step's test decides).
TEST(ActiveSetProbe, ConvergenceIsDeclaredOnlyByACleanFullStep) {
  const Mesh d = test::sphere(3);
  Remesher r(d, probe_params(d, 1.5));
  int steps = 0, probes = 0;
  bool converged = false;
  while (steps < 300 && !converged) {
    const ChangeSet cs = r.step();
    ++steps;
    probes += cs.counts.probed_vertices > 0;
    converged = r.converged();
    if (converged) {
      EXPECT_TRUE(clean_full_step(r, cs)) << "step " << steps;
    }
  }
  EXPECT_TRUE(converged) << "not converged after " << steps << " steps";
  EXPECT_GT(probes, 0);
  test::expect_link_valid(r, "converged sphere");
}

// The probe's answer for a would-be seed is where relaxing really takes the vertex, after the
// checks that follow finding the move (C(Delta) of the moved ring measured, triangles that could
// follow D kept so): a vertex whose move those checks veto is not seeded, since the step would
// then move nothing and the next probe ask the same question again (on bunny, relaxed in vertex
// classes, one vertex was seeded and left in place in every step for hundreds of steps).
// Vertices four rings apart are asked first and then relaxed one by one: each relaxation sees
// what its answer saw. (Not compared: an answer whose moved ring left the map it grew, which the
// relaxation grows once more; none on this mesh.)
TEST(ActiveSetProbe, CheckedAnswerIsWhereRelaxingTakesTheVertex) {
  const Mesh d = load_mesh(test::shared_mesh("fertility.off")).mesh;
  RemeshParams p;
  p.targets = EdgeTargets::from_length(Domain(d).mean_edge_length());
  Remesher r(d, p);
  for (int it = 0; it < 2; ++it) r.step();
  // Vertices at least four edges apart (an answer reads at most two rings around its vertex).
  std::vector<char> blocked(r.mesh().n_vertices(), 0);
  std::vector<VertexHandle> apart;
  for (auto v : r.mesh().vertices()) {
    if (blocked[v.idx()]) continue;
    apart.push_back(v);
    std::vector<char> seen(r.mesh().n_vertices(), 0);
    std::vector<VertexHandle> front{v};
    seen[v.idx()] = blocked[v.idx()] = 1;
    for (int ring = 0; ring < 3; ++ring) {
      std::vector<VertexHandle> next;
      for (auto u : front)
        for (auto n : r.mesh().vv_range(u))
          if (!seen[n.idx()]) {
            seen[n.idx()] = blocked[n.idx()] = 1;
            next.push_back(n);
          }
      front = std::move(next);
    }
  }
  std::vector<std::optional<Vec3>> checked;
  {
    const RemeshContext ctx = r.context();
    for (auto v : apart) {
      ParamCacheStats stats;
      (void)relaxation_target(ctx, v, stats);  // as the probe asks: the cheap answer first
      checked.push_back(checked_relaxation_target(ctx, v, stats));
    }
  }
  std::size_t compared = 0, moved = 0;
  for (std::size_t k = 0; k < apart.size(); ++k) {
    if (!checked[k]) continue;
    ++compared;
    const Vec3 before = r.mesh().point(apart[k]);
    r.relax(apart[k]);
    EXPECT_EQ(r.mesh().point(apart[k]), *checked[k]) << "vertex " << apart[k].idx();
    moved += r.mesh().point(apart[k]) != before;
  }
  EXPECT_GT(compared, 100u);
  EXPECT_GT(moved, compared / 2);
}
