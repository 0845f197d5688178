// Restricted steps visit only the elements around the active vertices (core/active_elements.h)
// and spread the whole-mesh check over slices (ActiveSetParams::check_slices): the walk gives
// the same mesh as the walk over all of M with the is_active test, and the sliced check still
// converges without any step working on all of M.
#include <gtest/gtest.h>

#include "core/domain.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

RemeshParams active_params(const Mesh& d, double factor, int check_slices) {
  RemeshParams p = test::active_set_params(d, factor);
  p.active_set.check_slices = check_slices;
  return p;
}

// Two engines in lockstep, one walking every element; an edit halfway (a region) reactivates an
// area. Returns how many steps were restricted.
int compare_walks(int check_slices) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p = active_params(d, 1.0, check_slices);
  Remesher walked(d, p);
  p.walk_all_elements = true;
  Remesher reference(d, p);
  int restricted = 0;
  test::step_side_by_side(
      walked, reference, 30, 15, [&](int it, const ChangeSet& a, const ChangeSet& b) {
        EXPECT_EQ(a.counts.active_vertices, b.counts.active_vertices) << "iteration " << it;
        EXPECT_EQ(a.counts.splits, b.counts.splits) << "iteration " << it;
        EXPECT_EQ(a.counts.collapses, b.counts.collapses) << "iteration " << it;
        EXPECT_EQ(a.counts.flips, b.counts.flips) << "iteration " << it;
        EXPECT_EQ(a.vertices_moved, b.vertices_moved) << "iteration " << it;
        EXPECT_EQ(a.faces_added, b.faces_added) << "iteration " << it;
        restricted += a.counts.active_vertices < a.num_vertices;
      });
  return restricted;
}

}  // namespace

TEST(ActiveSetWalk, RestrictedWalkEqualsTheWalkOverAllOfM) {
  const int restricted = compare_walks(1);
  EXPECT_GT(restricted, 10);  // the comparison covered restricted steps
}

TEST(ActiveSetWalk, RestrictedWalkEqualsTheWalkOverAllOfMWithSlicedChecks) {
  const int restricted = compare_walks(4);
  EXPECT_GT(restricted, 10);
}

TEST(ActiveSetWalk, ASlicedCheckStillConverges) {
  const Mesh d = test::sphere(3);
  RemeshParams p = active_params(d, 1.5, 4);
  Remesher r(d, p);
  int steps = 0;
  while (steps < 200 && !r.converged()) r.step(), ++steps;
  EXPECT_TRUE(r.converged()) << "not converged after " << steps << " iterations";
  test::expect_link_valid(r, "converged sphere");
}

// While the checks find work (kitten: the set grows back to about half of M after each), no step
// works on all of M, and every slice of a check is visited: K steps of a check together work on
// every vertex.
TEST(ActiveSetWalk, ABusyCheckIsSpreadOverItsSlices) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const int slices = 8;
  RemeshParams p = active_params(d, 1.0, slices);
  Remesher r(d, p);
  std::vector<ChangeSet> steps;
  for (int it = 0; it < 45; ++it) steps.push_back(r.step());
  std::size_t grew_back = 0;
  for (std::size_t i = static_cast<std::size_t>(p.active_set.full_iterations); i < steps.size();
       ++i) {
    EXPECT_LT(steps[i].counts.active_vertices, steps[i].num_vertices) << "step " << i + 1;
    grew_back +=
        i > 0 && steps[i].counts.active_vertices > 10 * steps[i - 1].counts.active_vertices;
  }
  EXPECT_GT(grew_back, 0u);  // a check started (and found work) within the run
  // Plain full checks on the same run do take full steps.
  p.active_set.check_slices = 1;
  Remesher full(d, p);
  std::size_t full_steps = 0;
  for (int it = 0; it < 45; ++it) {
    const ChangeSet cs = full.step();
    full_steps +=
        it >= p.active_set.full_iterations && cs.counts.active_vertices == cs.num_vertices;
  }
  EXPECT_GT(full_steps, 0u);
}

TEST(ActiveSetWalk, BadSliceCountIsRefused) {
  const Mesh d = test::sphere(1);
  RemeshParams p = active_params(d, 1.0, 0);
  EXPECT_NE(test::error_of([&] { Remesher r(d, p); }).find("check_slices"), std::string::npos);
}

// The sliver passes after a step's first look only at the faces the pass before left stuck or
// changed since (dcm.cpp, SliverRevisit); walk_all_elements makes every pass look at every face.
// Full steps of the thesis' iteration (no active set) on meshes with creases (features auto):
// the same operations and the same mesh.
TEST(ActiveSetWalk, SliverPassesAfterTheFirstMendWhatPassesOverEveryFaceMend) {
  for (const char* name : {"kitten.off", "fandisk.obj"}) {
    const Mesh d = load_mesh(test::shared_mesh(name)).mesh;
    RemeshParams p;
    p.targets = EdgeTargets::from_length(Domain(d).mean_edge_length());
    p.skeleton = select_features(d, FeatureOptions{});
    Remesher revisiting(d, p);
    p.walk_all_elements = true;
    Remesher reference(d, p);
    test::step_side_by_side(
        revisiting, reference, 5, -1, [&](int it, const ChangeSet& a, const ChangeSet& b) {
          EXPECT_EQ(a.counts.collapses, b.counts.collapses) << name << " iteration " << it;
          EXPECT_EQ(a.counts.flips, b.counts.flips) << name << " iteration " << it;
          EXPECT_EQ(a.counts.moves, b.counts.moves) << name << " iteration " << it;
          EXPECT_EQ(a.faces_added, b.faces_added) << name << " iteration " << it;
        });
  }
}
