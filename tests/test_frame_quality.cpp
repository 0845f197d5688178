// The frames' quality figures (server/frame_quality.h): kept per element and measured again only
// where a step changed M, they equal element_quality's figures after every step, with full and
// with active-set iterations, and after an edit outside a step (invalidate).
#ifdef DYNREMESH_HAVE_SERVICE
#include <gtest/gtest.h>

#include "core/domain.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "server/frame_quality.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

void expect_equal(const service::FrameFigures& f, const Mesh& m, int iteration) {
  const ElementQuality q = element_quality(m, std::nullopt);
  EXPECT_EQ(f.min_angle, q.min_angle) << "iteration " << iteration;
  EXPECT_EQ(f.mean_quality, q.mean_triangle_quality) << "iteration " << iteration;
  EXPECT_EQ(f.percent_valence_6, q.percent_interior_valence_6) << "iteration " << iteration;
  EXPECT_EQ(f.mean_edge_length, q.mean_edge_length) << "iteration " << iteration;
  EXPECT_EQ(f.vertices, q.vertices) << "iteration " << iteration;
  EXPECT_EQ(f.faces, q.faces) << "iteration " << iteration;
}

void follow_steps(bool active_set, int steps) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.7 * Domain(d).mean_edge_length());  // splits
  p.active_set.enabled = active_set;
  p.active_set.full_iterations = 2;
  p.active_set.tau = 0.1;
  Remesher r(d, p);
  service::FrameQuality fq;
  expect_equal(fq.figures(r.mesh(), nullptr), r.mesh(), 0);
  std::size_t incremental = 0;  // steps that moved few enough vertices to be followed
  for (int it = 1; it <= steps; ++it) {
    const ChangeSet cs = r.step();
    incremental += 8 * (cs.vertices_moved.size() + cs.vertices_added.size()) <= r.num_vertices();
    expect_equal(fq.figures(r.mesh(), &cs), r.mesh(), it);
  }
  if (active_set) {
    EXPECT_GT(incremental, 3u);
  }
  // A change outside a step: the relaxation of a few vertices by hand.
  fq.invalidate();
  int n = 0;
  for (auto v : r.mesh().vertices())
    if (n++ < 50) r.relax(v);
  expect_equal(fq.figures(r.mesh(), nullptr), r.mesh(), steps + 1);
  const ChangeSet cs = r.step();
  expect_equal(fq.figures(r.mesh(), &cs), r.mesh(), steps + 2);
}

TEST(FrameQuality, EqualsElementQualityAfterFullIterations) { follow_steps(false, 6); }

TEST(FrameQuality, EqualsElementQualityAfterActiveSetIterations) { follow_steps(true, 20); }

}  // namespace
}  // namespace dynremesh
#endif
