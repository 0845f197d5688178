#pragma once
// Invariants of a remesh that several test files check after every step.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/remesher.h"

namespace dynremesh::test {

// The link invariant: barycentrics valid and every vertex exactly at its lifted link point.
inline void expect_link_valid(const Remesher& r, const std::string& where) {
  const double tol = 1e-9 * r.domain().bbox_diagonal();
  std::size_t bad_bary = 0, bad_lift = 0;
  for (auto v : r.mesh().vertices()) {
    const LinkPoint& lp = r.link(v);
    if (!is_valid_link(r.domain(), lp)) ++bad_bary;
    if ((lift(r.domain(), lp) - r.mesh().point(v)).norm() > tol) ++bad_lift;
  }
  EXPECT_EQ(bad_bary, 0u) << where << ": invalid barycentrics";
  EXPECT_EQ(bad_lift, 0u) << where << ": vertices off their link point";
}

// 2-manifold: every edge has one or two faces, every vertex a single fan.
inline void expect_manifold(const Mesh& m, const std::string& where) {
  std::size_t bad = 0;
  for (auto v : m.vertices())
    if (!m.is_manifold(v)) ++bad;
  for (auto e : m.edges())
    if (m.is_boundary(e) && m.is_boundary(m.halfedge_handle(e, 0)) &&
        m.is_boundary(m.halfedge_handle(e, 1)))
      ++bad;
  EXPECT_EQ(bad, 0u) << where << ": non-manifold elements";
}

// Active-set parameters of the tests: tau 0.1, two full iterations first, at `factor` times D's
// mean edge.
inline RemeshParams active_set_params(const Mesh& d, double factor) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(factor * Domain(d).mean_edge_length());
  p.active_set.enabled = true;
  p.active_set.tau = 0.1;
  p.active_set.full_iterations = 2;
  return p;
}

// Same ids alive, same positions bit for bit, same faces.
inline void expect_same_mesh(const Mesh& a, const Mesh& b, int iteration) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices()) << "iteration " << iteration;
  ASSERT_EQ(a.n_faces(), b.n_faces()) << "iteration " << iteration;
  for (std::size_t i = 0; i < a.n_vertices(); ++i) {
    const VertexHandle v(static_cast<int>(i));
    ASSERT_EQ(a.status(v).deleted(), b.status(v).deleted()) << "vertex " << i;
    if (!a.status(v).deleted()) {
      ASSERT_EQ(a.point(v), b.point(v)) << "vertex " << i << ", iteration " << iteration;
    }
  }
  for (std::size_t i = 0; i < a.n_faces(); ++i) {
    const FaceHandle f(static_cast<int>(i));
    ASSERT_EQ(a.status(f).deleted(), b.status(f).deleted()) << "face " << i;
    if (a.status(f).deleted()) continue;
    std::vector<int> ca, cb;
    for (auto v : a.fv_range(f)) ca.push_back(v.idx());
    for (auto v : b.fv_range(f)) cb.push_back(v.idx());
    ASSERT_EQ(ca, cb) << "face " << i << ", iteration " << iteration;
  }
}

// Two remeshers of the same input stepped side by side for `steps` steps, both given the same
// edit: a ball region (4 L around vertex 0) from step `edit_at` on, cleared three steps later.
// After each step: `compare(iteration, a's change set, b's)`, then the two meshes and their
// convergence must be the same. Stops at a fatal failure.
template <class Compare>
void step_side_by_side(Remesher& a, Remesher& b, int steps, int edit_at, Compare compare) {
  for (int it = 1; it <= steps; ++it) {
    if (it == edit_at) {
      RegionSpec ball;
      ball.center = a.mesh().point(VertexHandle(0));
      ball.radius = 4 * a.params().targets.target();
      a.set_region(ball);
      b.set_region(ball);
    }
    if (it == edit_at + 3) {
      a.set_region({});
      b.set_region({});
    }
    const ChangeSet ca = a.step(), cb = b.step();
    compare(it, ca, cb);
    EXPECT_EQ(a.converged(), b.converged()) << "iteration " << it;
    expect_same_mesh(a.mesh(), b.mesh(), it);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

}  // namespace dynremesh::test
