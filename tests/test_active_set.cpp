// Active-set iterations (core/active_set.h): a restricted step leaves every vertex away from
// the active set bit for bit, an edit reactivates its area, and whole-mesh convergence still
// happens.
#include <gtest/gtest.h>

#include <deque>

#include "core/domain.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

// Steps until a step works on fewer than `share` of the vertices (the active set took over).
void step_until_restricted(Remesher& r, double share) {
  for (int i = 0; i < 60; ++i) {
    const ChangeSet cs = r.step();
    if (cs.counts.active_vertices < share * static_cast<double>(cs.num_vertices)) return;
  }
  FAIL() << "the active set never shrank below " << share;
}

// Graph distance of every vertex from the next step's seeds (-1: unreachable).
std::vector<int> distance_from_seeds(const Remesher& r) {
  const Mesh& m = r.mesh();
  std::vector<int> dist(m.n_vertices(), -1);
  std::deque<VertexHandle> queue;
  for (auto v : m.vertices())
    if (r.active_set()->is_seed(v)) {
      dist[v.idx()] = 0;
      queue.push_back(v);
    }
  while (!queue.empty()) {
    const VertexHandle v = queue.front();
    queue.pop_front();
    for (auto n : m.vv_range(v))
      if (dist[n.idx()] < 0) {
        dist[n.idx()] = dist[v.idx()] + 1;
        queue.push_back(n);
      }
  }
  return dist;
}

Mesh kitten() { return load_mesh(test::shared_mesh("kitten.off")).mesh; }

}  // namespace

TEST(ActiveSet, VerticesAwayFromTheActiveSetAreBitIdentical) {
  const Mesh d = kitten();
  Remesher r(d, test::active_set_params(d, 1.0));
  step_until_restricted(r, 0.5);
  ASSERT_NE(r.active_set(), nullptr);
  const std::vector<int> dist = distance_from_seeds(r);
  std::vector<Vec3> before(r.mesh().n_vertices());
  for (auto v : r.mesh().vertices()) before[v.idx()] = r.mesh().point(v);

  const ChangeSet cs = r.step();
  ASSERT_LT(cs.counts.active_vertices, cs.num_vertices);  // a restricted step
  EXPECT_FALSE(cs.vertices_moved.empty());                // which still did something
  const int rings = r.params().active_set.rings;
  std::size_t far = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const VertexHandle v(static_cast<int>(i));
    if (r.mesh().status(v).deleted() || (dist[i] >= 0 && dist[i] <= rings)) continue;
    ++far;
    EXPECT_EQ(r.mesh().point(v), before[i]) << "vertex " << i << " at distance " << dist[i];
  }
  EXPECT_GT(far, r.num_vertices() / 3);  // most of M was left alone
  test::expect_link_valid(r, "after a restricted step");
}

TEST(ActiveSet, ARegionEditReactivatesItsArea) {
  const Mesh d = kitten();
  const RemeshParams p = test::active_set_params(d, 1.0);
  // Two engines in lockstep (the remesher is deterministic); only one gets the edit.
  Remesher edited(d, p), control(d, p);
  step_until_restricted(edited, 0.2);
  while (control.iteration() < edited.iteration()) control.step();
  // A ball around a vertex far from every seed: without an edit nothing in it moves.
  const std::vector<int> dist = distance_from_seeds(edited);
  VertexHandle centre;
  for (auto v : edited.mesh().vertices())
    if (dist[v.idx()] < 0 || dist[v.idx()] > 6) {
      centre = v;
      break;
    }
  ASSERT_TRUE(centre.is_valid());
  RegionSpec ball;
  ball.center = edited.mesh().point(centre);
  ball.radius = 2.5 * edited.params().targets.target();
  edited.set_region(ball);

  std::vector<VertexHandle> inside;
  for (auto v : edited.mesh().vertices())
    if ((edited.mesh().point(v) - *ball.center).norm() < ball.radius) inside.push_back(v);
  ASSERT_GT(inside.size(), 10u);
  for (auto v : inside) EXPECT_TRUE(edited.active_set()->is_seed(v));
  std::vector<Vec3> before;
  for (auto v : inside) before.push_back(edited.mesh().point(v));

  edited.step();
  control.step();
  std::size_t moved_edited = 0, moved_control = 0;
  for (std::size_t i = 0; i < inside.size(); ++i) {
    moved_edited += edited.mesh().point(inside[i]) != before[i];
    moved_control += control.mesh().point(inside[i]) != before[i];
  }
  EXPECT_GT(moved_edited, 0u);
  EXPECT_EQ(moved_control, 0u);

  // New targets concern all of M: the next step is a full one.
  edited.set_targets(EdgeTargets::from_length(1.1 * p.targets.target()));
  const ChangeSet cs = edited.step();
  EXPECT_EQ(cs.counts.active_vertices, cs.num_vertices);
}

TEST(ActiveSet, TheWholeMeshStillConverges) {
  const Mesh d = test::sphere(3);
  RemeshParams p = test::active_set_params(d, 1.5);
  Remesher r(d, p);
  Remesher::RunOptions run;
  run.max_iterations = 100;
  run.until_converged = true;
  const int done = r.run(run);
  EXPECT_TRUE(r.converged()) << "not converged after " << done << " iterations";
  test::expect_link_valid(r, "converged sphere");
}

TEST(ActiveSet, BadParametersAreRefused) {
  const Mesh d = test::sphere(1);
  RemeshParams p = test::active_set_params(d, 1.0);
  p.active_set.tau = -1;
  EXPECT_NE(test::error_of([&] { Remesher r(d, p); }).find("tau"), std::string::npos);
  p.active_set.tau = 0.1;
  p.active_set.rings = -1;
  EXPECT_NE(test::error_of([&] { Remesher r(d, p); }).find("rings"), std::string::npos);
}

TEST(ActiveSet, DMovingAVertexIsNoMoveOfTheRelaxations) {
  // A vertex D carried (Remesher::move_domain re-lifts it) moved with its surface; only what the
  // relaxation does after that counts towards tau L. Otherwise a drag whose faces keep their
  // shape would seed every carried vertex at its next small move, and its ring with it.
  const Mesh m = test::flat_grid(4);
  ActiveSetParams params;
  params.enabled = true;
  params.in_focus = true;
  const double length = 0.25;
  ActiveSet set(m, params, [&](VertexHandle) { return length; });
  const VertexHandle v(6);
  const Vec3 carried = m.point(v) + Vec3(0, 0, 2 * length);  // far beyond tau L
  DomainChange change;
  change.relifted = {v};
  change.shifts = {carried - m.point(v)};
  set.domain_moved(change);
  const Vec3 small(0.5 * params.tau * length, 0, 0);
  EXPECT_FALSE(set.would_seed(v, carried + small));
  EXPECT_TRUE(set.would_seed(v, carried + 3.0 * small));  // beyond tau L of the carried anchor
  EXPECT_TRUE(set.would_seed(VertexHandle(5), m.point(VertexHandle(5)) + Vec3(0, 0, 2 * length)));
}

TEST(ActiveSet, StrainSeedsRelaxAloneUntilTheyMoveByTauL) {
  // A modeling drag (EditRemesher) seeds the vertices over strained faces without their rings:
  // a strain seed is active alone, an ordinary seed brings its ring, and a strain seed whose
  // relaxation moves it beyond tau L becomes an ordinary seed of the next step.
  const Mesh m = test::flat_grid(4);
  const double length = 0.25;
  const VertexHandle v(12), w(0);  // two edges apart at least
  auto active_after = [&](bool with_rings, bool move_beyond_tau) {
    ActiveSetParams params;
    params.enabled = true;
    params.in_focus = true;
    params.strain_seeds_with_rings = with_rings;
    ActiveSet set(m, params, [&](VertexHandle) { return length; });
    DomainChange change;
    change.relifted = change.strained_relifted = {v};
    change.shifts = {Vec3(0, 0, 0)};
    set.domain_moved(change);
    if (move_beyond_tau) {
      OpData d;
      d.vertex = v;
      d.position = m.point(v) + Vec3(2 * params.tau * length, 0, 0);
      set.post_move(d);
    }
    set.activate(w);
    std::vector<char> active;
    EXPECT_EQ(set.next_step(params.full_iterations, active), ActiveSet::Step::Restricted);
    return active;
  };
  auto count = [](const std::vector<char>& a) { return std::count(a.begin(), a.end(), 1); };
  auto ring_active = [&](const std::vector<char>& a, VertexHandle c) {
    for (auto n : m.vv_range(c))
      if (!a[n.idx()]) return false;
    return true;
  };
  const std::vector<char> ringless = active_after(false, false);
  EXPECT_TRUE(ringless[v.idx()]);
  EXPECT_TRUE(ring_active(ringless, w));                                // the ordinary seed's ring
  EXPECT_EQ(count(ringless), 1 + 1 + static_cast<long>(m.valence(w)));  // v alone
  const std::vector<char> ringed = active_after(true, false);
  EXPECT_TRUE(ring_active(ringed, v));
  const std::vector<char> moved = active_after(false, true);
  EXPECT_TRUE(ring_active(moved, v));
  EXPECT_EQ(moved, ringed);
}
