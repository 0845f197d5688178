// The Remesher on several threads (RemeshParams::threads): the relaxation sweep in vertex classes
// (RemeshParams::relax_in_classes) plans each class's moves concurrently and makes them in vertex
// order, the sweep in parts (RemeshParams::relax_parts) relaxes the insides of slabs of M at the
// same time, and the active set's probe (in sessions) asks its vertices concurrently, so the thread
// count must leave no trace: the same mesh after every step on 1, 2 and 3 threads.
#include <gtest/gtest.h>

#include <string>

#include "core/active_set.h"
#include "core/domain.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/relaxation_parts.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

// What a session runs: active set with the probe, relaxation in classes.
RemeshParams session_like(const Mesh& d, double factor, int threads) {
  RemeshParams p = test::active_set_params(d, factor);
  p.active_set.probe = true;
  p.relax_in_classes = true;
  p.threads = threads;
  return p;
}

// Steps three remeshers of the same input on 1, 2 and 3 threads side by side and compares them
// after every step; counts the steps whose probe asked vertices into `probes`.
void expect_same_on_any_thread_count(const Mesh& d, const RemeshParams& base, int steps,
                                     int& probes) {
  std::vector<std::unique_ptr<Remesher>> runs;
  for (int threads : {1, 2, 3}) {
    RemeshParams p = base;
    p.threads = threads;
    runs.push_back(std::make_unique<Remesher>(d, p));
  }
  probes = 0;
  for (int it = 1; it <= steps; ++it) {
    const ChangeSet a = runs[0]->step();
    probes += a.counts.probed_vertices > 0;
    for (std::size_t k = 1; k < runs.size(); ++k) {
      const ChangeSet b = runs[k]->step();
      EXPECT_EQ(a.counts.moves, b.counts.moves) << "iteration " << it;
      EXPECT_EQ(a.counts.cache_misses, b.counts.cache_misses) << "iteration " << it;
      EXPECT_EQ(a.counts.probed_vertices, b.counts.probed_vertices) << "iteration " << it;
      EXPECT_EQ(a.vertices_moved, b.vertices_moved) << "iteration " << it;
      EXPECT_EQ(runs[0]->converged(), runs[k]->converged()) << "iteration " << it;
      test::expect_same_mesh(runs[0]->mesh(), runs[k]->mesh(), it);
      if (::testing::Test::HasFatalFailure()) return;
      for (auto v : runs[0]->mesh().vertices()) {
        const LinkPoint &la = runs[0]->link(v), &lb = runs[k]->link(v);
        ASSERT_EQ(la.face, lb.face) << "vertex " << v.idx() << ", iteration " << it;
        ASSERT_EQ(la.bary, lb.bary) << "vertex " << v.idx() << ", iteration " << it;
      }
    }
  }
}

// A sweep in another order (`variant`: classes or parts) changes the order of the Gauss-Seidel
// sweep, not what a step does with a vertex: the mesh stays valid and its quality is that of the
// vertex-order sweep within a small margin.
void expect_quality_like_vertex_order(const Mesh& d, const RemeshParams& variant,
                                      const std::string& name) {
  Remesher other(d, variant);
  RemeshParams p = variant;
  p.relax_in_classes = false;
  p.relax_parts = 0;
  p.threads = 1;
  Remesher in_order(d, p);
  for (int it = 1; it <= 20; ++it) {
    other.step();
    in_order.step();
    test::expect_link_valid(other, name + ", iteration " + std::to_string(it));
    test::expect_manifold(other.mesh(), name + ", iteration " + std::to_string(it));
  }
  const QualityReport a = quality(d, other.result(), p.targets.target());
  const QualityReport b = quality(d, in_order.result(), p.targets.target());
  EXPECT_NEAR(a.result.mean_triangle_quality, b.result.mean_triangle_quality, 0.01);
  EXPECT_GE(a.result.min_angle, b.result.min_angle - 5.0);
  EXPECT_EQ(a.fold_overs, b.fold_overs);
}

}  // namespace

// kitten at its mean edge: full steps, restricted steps and several probes (the set runs empty
// again and again there, test_active_probe.cpp).
TEST(RemesherClassOrder, SameMeshOnAnyThreadCount) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  int probes = 0;
  expect_same_on_any_thread_count(d, session_like(d, 1.0, 1), 40, probes);
  EXPECT_GE(probes, 2);  // the probe's concurrent asking was compared too
}

// The sessions' default: the sweep in vertex order, only the probe's questions on several
// threads.
TEST(RemesherClassOrder, SameMeshOnAnyThreadCountInVertexOrder) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p = session_like(d, 1.0, 1);
  p.relax_in_classes = false;
  int probes = 0;
  expect_same_on_any_thread_count(d, p, 40, probes);
  EXPECT_GE(probes, 2);
}

// fandisk with its skeleton: bone vertices slide along D's creases, corners stay.
TEST(RemesherClassOrder, SameMeshOnAnyThreadCountWithSkeleton) {
  const Mesh d = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  RemeshParams p = session_like(d, 1.0, 1);
  p.skeleton = select_features(d, FeatureOptions{});
  int probes = 0;
  expect_same_on_any_thread_count(d, p, 12, probes);
}

// Classes change the order of the Gauss-Seidel sweep, not what a step does with a vertex.
TEST(RemesherClassOrder, QualityLikeVertexOrder) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  expect_quality_like_vertex_order(d, session_like(d, 1.0, 2), "classes");
}

// The sweep in parts (RemeshParams::relax_parts, core/relaxation_parts.h): two vertices inside
// different slabs are at least five edges apart, so a move of one writes nothing the other's
// plan reads (its 1-ring and the faces around its neighbours, relaxation_classes.h); every
// vertex is inside one slab or in the band, and the band is a thin layer.
TEST(RelaxationParts, InsidesOfDifferentSlabsAreFiveEdgesApart) {
  const Mesh d = load_mesh(test::shared_mesh("bunny.off")).mesh;
  std::vector<VertexHandle> all(d.vertices().begin(), d.vertices().end());
  for (int parts : {2, 3}) {
    const RelaxationParts split = split_into_parts(d, all, parts);
    ASSERT_EQ(split.inside.size(), static_cast<std::size_t>(parts));
    std::vector<int> slab(d.n_vertices(), -1);  // -1: band
    std::size_t counted = split.band.size();
    for (int k = 0; k < parts; ++k) {
      counted += split.inside[k].size();
      EXPECT_GT(split.inside[k].size(), all.size() / (2 * parts)) << parts << " parts, slab " << k;
      for (auto v : split.inside[k]) slab[v.idx()] = k;
    }
    EXPECT_EQ(counted, all.size());
    EXPECT_LT(split.band.size(), all.size() / 10) << parts << " parts";
    for (int k = 0; k < parts; ++k) {
      // Four rings around the other slabs' insides reach nothing inside slab k.
      std::vector<VertexHandle> others;
      std::vector<char> near(d.n_vertices(), 0);
      for (int j = 0; j < parts; ++j)
        if (j != k)
          for (auto v : split.inside[j]) {
            others.push_back(v);
            near[v.idx()] = 1;
          }
      mark_rings(d, others, 4, near);
      for (auto v : split.inside[k])
        ASSERT_FALSE(near[v.idx()]) << "vertex " << v.idx() << " inside slab " << k << " of "
                                    << parts << " is at most four edges from another slab's inside";
    }
  }
}

// The sessions' default: the sweep in two parts, the probe on several threads. The result
// depends on the parts, never on the threads that run them.
TEST(RelaxationParts, SameMeshOnAnyThreadCount) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p = session_like(d, 1.0, 1);
  p.relax_in_classes = false;
  p.relax_parts = 2;
  int probes = 0;
  expect_same_on_any_thread_count(d, p, 40, probes);
  EXPECT_GE(probes, 2);
}

TEST(RelaxationParts, SameMeshOnAnyThreadCountWithSkeleton) {
  const Mesh d = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  RemeshParams p = session_like(d, 0.6, 1);  // enough vertices for the parts (kMinPartsSweep)
  p.relax_in_classes = false;
  p.relax_parts = 3;
  p.skeleton = select_features(d, FeatureOptions{});
  int probes = 0;
  expect_same_on_any_thread_count(d, p, 8, probes);
}

// Parts change the sweep's order only in the band.
TEST(RelaxationParts, QualityLikeVertexOrder) {
  const Mesh d = load_mesh(test::shared_mesh("kitten.off")).mesh;
  RemeshParams p = session_like(d, 1.0, 2);
  p.relax_in_classes = false;
  p.relax_parts = 2;
  expect_quality_like_vertex_order(d, p, "parts");
}
