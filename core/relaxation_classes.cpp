#include "core/relaxation_classes.h"

#include <algorithm>
#include <bit>
#include <cstdint>

namespace dynremesh {

std::vector<std::vector<std::size_t>> disjoint_classes(
    std::size_t n, std::size_t num_vertices,
    const std::function<void(std::size_t, std::vector<VertexHandle>&)>& core) {
  // Per vertex, the classes holding it: the first 64 as bits (a mesh needs 14-15 classes), the
  // rest in a list (only at vertices of very high valence). The greedy choice is the same either
  // way: the first class none of the item's vertices is in.
  constexpr std::size_t kBits = 64;
  std::vector<std::uint64_t> low(num_vertices, 0);
  std::vector<std::vector<int>> high;  // per vertex, classes >= kBits; sized on first use
  std::vector<std::size_t> seen_by;    // per class >= kBits: the last item that met it
  std::vector<std::vector<std::size_t>> classes;
  std::vector<VertexHandle> vertices;
  for (std::size_t i = 0; i < n; ++i) {
    vertices.clear();
    core(i, vertices);
    std::uint64_t taken = 0;
    for (auto v : vertices) taken |= low[v.idx()];
    std::size_t c = 0;
    if (~taken != 0) {
      c = static_cast<std::size_t>(std::countr_zero(~taken));
    } else {
      if (!high.empty())
        for (auto v : vertices)
          for (int h : high[v.idx()]) seen_by[h - kBits] = i;
      c = kBits;
      while (c < classes.size() && seen_by[c - kBits] == i) ++c;
    }
    if (c == classes.size()) {
      classes.emplace_back();
      if (c >= kBits) seen_by.push_back(n);  // no item yet
    }
    classes[c].push_back(i);
    if (c < kBits) {
      for (auto v : vertices) low[v.idx()] |= std::uint64_t{1} << c;
    } else {
      high.resize(num_vertices);
      for (auto v : vertices) high[v.idx()].push_back(static_cast<int>(c));
    }
  }
  return classes;
}

std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m) {
  const std::vector<VertexHandle> live(m.vertices().begin(), m.vertices().end());
  return distance2_classes(m, live);
}

std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m,
                                                         std::span<const VertexHandle> vertices) {
  const auto items = disjoint_classes(vertices.size(), m.n_vertices(),
                                      [&](std::size_t i, std::vector<VertexHandle>& out) {
                                        out.push_back(vertices[i]);
                                        for (auto n : m.vv_range(vertices[i])) out.push_back(n);
                                      });
  std::vector<std::vector<VertexHandle>> classes;
  for (const auto& members : items) {
    classes.emplace_back();
    for (std::size_t i : members) classes.back().push_back(vertices[i]);
  }
  return classes;
}

}  // namespace dynremesh
