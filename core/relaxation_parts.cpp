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
  // The slab of every vertex of M (read-only neighbours too: a move reads them).
  std::vector<int> slab(m.n_vertices(), 0);
  for (auto v : m.vertices())
    slab[v.idx()] = static_cast<int>(std::upper_bound(cuts.begin(), cuts.end(), m.point(v)[axis]) -
                                     cuts.begin());
  // A vertex has a vertex of another slab within two edges exactly when an edge between slabs
  // has an end within one edge of it.
  std::vector<char> cut_end(m.n_vertices(), 0);
  for (auto e : m.edges()) {
    if (m.status(e).deleted()) continue;
    const auto h = m.halfedge_handle(e, 0);
    const auto a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    if (slab[a.idx()] != slab[b.idx()]) cut_end[a.idx()] = cut_end[b.idx()] = 1;
  }
  auto near_cut = [&](VertexHandle v) {
    if (cut_end[v.idx()]) return true;
    for (auto n : m.vv_range(v))
      if (cut_end[n.idx()]) return true;
    return false;
  };
  for (auto v : vertices) {
    if (near_cut(v))
      out.band.push_back(v);
    else
      out.inside[static_cast<std::size_t>(slab[v.idx()])].push_back(v);
  }
  return out;
}

}  // namespace dynremesh
