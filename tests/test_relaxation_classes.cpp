// Vertex classes for concurrent relaxation (core/relaxation_classes.h) and the two halves of a
// relaxation move (plan_relax_in, make_planned_move).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <set>
#include <stdexcept>

#include "core/io.h"
#include "core/relaxation_classes.h"
#include "core/remesher.h"
#include "core/uniform_refinement.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

// The vertices within two edges of v (v itself included).
std::set<int> within_two(const Mesh& m, VertexHandle v) {
  std::set<int> out{v.idx()};
  for (auto n : m.vv_range(v)) {
    out.insert(n.idx());
    for (auto nn : m.vv_range(n)) out.insert(nn.idx());
  }
  return out;
}

TEST(RelaxationClasses, EveryVertexOnceAndClassMatesThreeEdgesApart) {
  const Mesh m = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const auto classes = distance2_classes(m);
  std::vector<int> seen(m.n_vertices(), 0);
  for (const auto& members : classes) {
    std::set<int> ids;
    for (auto v : members) {
      ++seen[v.idx()];
      ids.insert(v.idx());
    }
    for (auto v : members)
      for (int u : within_two(m, v))
        if (u != v.idx()) {
          EXPECT_FALSE(ids.count(u)) << v.idx() << " and " << u << " share a class";
        }
    for (std::size_t i = 1; i < members.size(); ++i)
      EXPECT_LT(members[i - 1].idx(), members[i].idx());
  }
  for (auto v : m.vertices()) EXPECT_EQ(seen[v.idx()], 1) << "vertex " << v.idx();
  // A closed 1-ring is pairwise within two edges, so a valence-6 vertex and its ring need 7
  // classes; greedy colouring should stay within a small multiple of that.
  EXPECT_GE(classes.size(), 7u);
  EXPECT_LE(classes.size(), 40u);
}

TEST(RelaxationClasses, DisjointClassesNeverShareAVertex) {
  const Mesh m = load_mesh(test::shared_mesh("kitten.off")).mesh;
  std::vector<FaceHandle> faces(m.faces().begin(), m.faces().end());
  const auto classes = disjoint_classes(faces.size(), m.n_vertices(),
                                        [&](std::size_t i, std::vector<VertexHandle>& out) {
                                          for (auto v : m.fv_range(faces[i])) out.push_back(v);
                                        });
  std::size_t total = 0;
  for (const auto& members : classes) {
    std::set<int> used;
    for (std::size_t i : members)
      for (auto v : m.fv_range(faces[i]))
        EXPECT_TRUE(used.insert(v.idx()).second) << "face " << i << " shares vertex " << v.idx();
    total += members.size();
  }
  EXPECT_EQ(total, faces.size());
}

// The greedy rule, item by item, also past the 64 classes the colouring keeps as bits: each item
// is in the first class that holds no earlier item sharing a vertex with it. Items here are sets
// of vertices drawn so that 150 items share vertex 0 (150 classes at least).
TEST(RelaxationClasses, DisjointClassesAreTheGreedyColouringBeyondSixtyFourClasses) {
  const std::size_t n = 600, num_vertices = 400;
  std::vector<std::vector<VertexHandle>> items(n);
  std::uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state >> 8;
  };
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 4 == 0) items[i].push_back(VertexHandle(0));
    for (int k = 0; k < 5; ++k)
      items[i].push_back(VertexHandle(static_cast<int>(1 + next() % (num_vertices - 1))));
  }
  const auto classes = disjoint_classes(
      n, num_vertices, [&](std::size_t i, std::vector<VertexHandle>& out) { out = items[i]; });
  ASSERT_GE(classes.size(), 150u);
  std::vector<int> class_of(n, -1);
  for (std::size_t c = 0; c < classes.size(); ++c)
    for (std::size_t i : classes[c]) class_of[i] = static_cast<int>(c);
  auto meet = [&](std::size_t a, std::size_t b) {
    for (auto u : items[a])
      for (auto v : items[b])
        if (u == v) return true;
    return false;
  };
  for (std::size_t i = 0; i < n; ++i) {
    ASSERT_GE(class_of[i], 0) << "item " << i;
    std::vector<char> blocked(classes.size(), 0);
    for (std::size_t j = 0; j < i; ++j)
      if (meet(i, j)) blocked[class_of[j]] = 1;
    int first = 0;
    while (first < static_cast<int>(blocked.size()) && blocked[first]) ++first;
    ASSERT_EQ(class_of[i], first) << "item " << i;
  }
}

TEST(RelaxationClasses, EachItemRunsOnceOnAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    std::vector<std::atomic<int>> runs(1000);
    for_each_concurrently(runs.size(), threads, [&](std::size_t i) { ++runs[i]; });
    for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i], 1) << i << ", " << threads;
  }
}

TEST(RelaxationClasses, ChunksCoverEveryIdOnceInOrder) {
  for (std::size_t n : {0u, 1u, 4095u, 4096u, 10001u})
    for (int threads : {1, 2}) {
      std::vector<std::atomic<int>> runs(n);
      std::vector<std::array<std::size_t, 2>> ranges((n + 4095) / 4096);
      for_each_chunk(n, 4096, threads, [&](std::size_t c, std::size_t begin, std::size_t end) {
        ranges[c] = {begin, end};
        for (std::size_t i = begin; i < end; ++i) ++runs[i];
      });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i], 1) << i << " of " << n;
      for (std::size_t c = 0; c < ranges.size(); ++c) {
        EXPECT_EQ(ranges[c][0], c * 4096) << "chunk " << c << " of " << n;
        EXPECT_EQ(ranges[c][1], std::min(n, (c + 1) * 4096)) << "chunk " << c << " of " << n;
      }
    }
  EXPECT_THROW(for_each_chunk(10, 0, 1, [](std::size_t, std::size_t, std::size_t) {}),
               std::invalid_argument);
}

TEST(RelaxationClasses, AnExceptionReachesTheCaller) {
  EXPECT_THROW(for_each_concurrently(1000, 2,
                                     [](std::size_t i) {
                                       if (i == 517) throw std::runtime_error("item 517");
                                     }),
               std::runtime_error);
}

TEST(RelaxationClasses, PlannedThenMadeIsTheSameAsRelaxingAtOnce) {
  // Two remeshers on the same sphere: one relaxes every vertex at once, the other plans a whole
  // class first and makes the moves afterwards. Class mates read nothing the others write, so
  // both end bit for bit alike.
  const Mesh d = test::sphere(3);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.5 * mean_edge_length(d));
  Remesher at_once(d, p), planned(d, p);
  at_once.step();
  planned.step();
  const auto classes = distance2_classes(planned.mesh());
  std::size_t moved = 0;
  for (const auto& members : classes) {
    std::vector<PlannedMove> plans;
    std::vector<LocalParamPtr> maps;
    for (auto v : members) {
      maps.push_back(ring_map(planned, v));
      plans.push_back(maps.back() ? planned.plan_relax(v, *maps.back()) : PlannedMove());
    }
    for (std::size_t k = 0; k < members.size(); ++k) {
      if (!maps[k]) continue;
      moved += planned.make_move(plans[k]) == RelaxOutcome::Moved;
      const auto map = ring_map(at_once, members[k]);
      ASSERT_TRUE(map);
      at_once.relax(members[k], *map);
    }
  }
  EXPECT_GT(moved, 0u);
  for (auto v : planned.mesh().vertices())
    ASSERT_EQ(planned.mesh().point(v), at_once.mesh().point(v)) << "vertex " << v.idx();
}

}  // namespace
}  // namespace dynremesh
