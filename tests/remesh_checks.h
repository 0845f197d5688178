#pragma once
// Invariants of a remesh that several test files check after every step.
#include <gtest/gtest.h>

#include <string>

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

}  // namespace dynremesh::test
