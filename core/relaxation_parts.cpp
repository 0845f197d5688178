#include "core/relaxation_parts.h"

#include <algorithm>

namespace dynremesh {

namespace {

// The axis (0, 1, 2) along which the points of `vertices` spread most.
int longest_axis(const Mesh& m, std::span<const VertexHandle> vertices) {
  Vec3 lo = m.point(vertices.front()), hi = lo;
  for (auto v : vertices) {
    lo.minimize(m.point(v));
    hi.maximize(m.point(v));
  }
  const Vec3 extent = hi - lo;
  return extent[0] >= extent[1] && extent[0] >= extent[2] ? 0 : extent[1] >= extent[2] ? 1 : 2;
}

// parts - 1 ascending cut values: quantiles of the vertices' coordinates along `axis`.
std::vector<double> cuts_along(const Mesh& m, std::span<const VertexHandle> vertices, int axis,
                               int parts) {
  std::vector<double> x;
  x.reserve(vertices.size());
  for (auto v : vertices) x.push_back(m.point(v)[axis]);
  std::sort(x.begin(), x.end());
  std::vector<double> cuts;
  for (int k = 1; k < parts; ++k) cuts.push_back(x[x.size() * static_cast<std::size_t>(k) / parts]);
  return cuts;
}

}  // namespace

RelaxationParts split_into_parts(const Mesh& m, std::span<const VertexHandle> vertices, int parts) {
  RelaxationParts out;
  parts = std::max(parts, 1);
  out.inside.resize(static_cast<std::size_t>(parts));
  if (vertices.empty()) return out;
  const int axis = longest_axis(m, vertices);
  const std::vector<double> cuts = cuts_along(m, vertices, axis, parts);
  // The slab of a vertex (a neighbour that is not relaxed too: a move reads it), worked out when
  // first asked.
  std::vector<int> slab_memo(m.n_vertices(), -1);
  auto slab_of = [&](VertexHandle v) {
    int& slab = slab_memo[static_cast<std::size_t>(v.idx())];
    if (slab < 0)
      slab = static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), m.point(v)[axis]) -
                              cuts.begin());
    return slab;
  };
  // Whether an edge between slabs ends at u, worked out when first asked. A vertex has a vertex
  // of another slab within two edges exactly when such an edge ends within one edge of it; only
  // the rings of the given vertices are looked at, so a restricted step's few vertices cost
  // nothing elsewhere.
  std::vector<signed char> cut_memo(m.n_vertices(), -1);
  auto cut_end = [&](VertexHandle u) {
    signed char& cut = cut_memo[static_cast<std::size_t>(u.idx())];
    if (cut < 0) {
      cut = 0;
      for (auto w : m.vv_range(u))
        if (slab_of(w) != slab_of(u)) cut = 1;
    }
    return cut == 1;
  };
  auto near_cut = [&](VertexHandle v) {
    if (cut_end(v)) return true;
    for (auto u : m.vv_range(v))
      if (cut_end(u)) return true;
    return false;
  };
  for (auto v : vertices) {
    if (near_cut(v))
      out.band.push_back(v);
    else
      out.inside[static_cast<std::size_t>(slab_of(v))].push_back(v);
  }
  return out;
}

}  // namespace dynremesh
