#pragma once
// The service's core invariant as a test helper: a client replica equals M — the same live
// vertex and face ids, the same corners, positions within half a quantization step.
#include <gtest/gtest.h>

#include <cmath>

#include "client/replica.h"
#include "codec/codec.h"
#include "core/mesh.h"

namespace dynremesh::test {

inline void expect_replica_equals(const client::Replica& r, const Mesh& m,
                                  const wire::Quantization& q) {
  std::size_t nv = 0, nf = 0;
  const float tol = q.step() * 0.5f * 1.001f + 1e-6f * q.range;
  for (auto v : m.vertices()) {
    ++nv;
    ASSERT_TRUE(r.has_vertex(v.idx())) << "vertex " << v.idx();
    const auto& p = r.position(v.idx());
    for (int k = 0; k < 3; ++k)
      ASSERT_LE(std::abs(p[k] - m.point(v)[k]), tol) << "vertex " << v.idx() << " axis " << k;
  }
  for (auto f : m.faces()) {
    ++nf;
    ASSERT_TRUE(r.has_face(f.idx())) << "face " << f.idx();
    wire::Tri t{};
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = v.idx();
    ASSERT_EQ(r.face(f.idx()), wire::canonical(t)) << "face " << f.idx();
  }
  EXPECT_EQ(r.num_vertices(), nv);
  EXPECT_EQ(r.num_faces(), nf);
}

}  // namespace dynremesh::test
