#include "core/ridge_closing.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <map>

#include "core/curvature_field.h"

namespace dynremesh {

namespace {
class RidgeGraph {
 public:
  RidgeGraph(const Mesh& d, const std::vector<std::pair<int, int>>& bones)
      : d_(d), on_(d.n_edges(), 0), degree_(d.n_vertices(), 0) {
    for (const auto& [a, b] : bones)
      add(d_.edge_handle(d_.find_halfedge(VertexHandle(a), VertexHandle(b))));
  }
  bool on(EdgeHandle e) const { return on_[e.idx()]; }
  int degree(VertexHandle v) const { return degree_[v.idx()]; }
  // Adds e to the graph and to `bones`; false if it was there already.
  bool add(EdgeHandle e, std::vector<std::pair<int, int>>* bones = nullptr) {
    if (on_[e.idx()]) return false;
    on_[e.idx()] = 1;
    const auto h = d_.halfedge_handle(e, 0);
    ++degree_[d_.from_vertex_handle(h).idx()];
    ++degree_[d_.to_vertex_handle(h).idx()];
    if (bones) bones->emplace_back(d_.from_vertex_handle(h).idx(), d_.to_vertex_handle(h).idx());
    return true;
  }
  // The other end of the only ridge edge at a chain end.
  VertexHandle previous(VertexHandle end) const {
    for (auto h : d_.voh_range(end))
      if (on(d_.edge_handle(h))) return d_.to_vertex_handle(h);
    return VertexHandle();
  }

 private:
  const Mesh& d_;
  std::vector<char> on_;
  std::vector<int> degree_;
};

// A walk from a chain end along the crest: the halfedges taken, and whether it ended on the ridge
// graph.
struct Walk {
  std::vector<HalfedgeHandle> steps;
  bool reached = false;
};

// Each step takes the edge whose midpoint stands highest in the field among those less than 90
// degrees from the last step's direction (the thesis' discretized search direction, 3.3.2).
Walk walk_crest(const Mesh& d, const CurvatureField& field, const RidgeGraph& graph,
                VertexHandle end, int max_edges) {
  Walk walk;
  VertexHandle at = end;
  VertexHandle came = graph.previous(end);
  for (int step = 0; step < max_edges; ++step) {
    const Vec3 direction = d.point(at) - d.point(came);
    HalfedgeHandle best;
    double height = 0;
    for (auto h : d.voh_range(at)) {
      const VertexHandle n = d.to_vertex_handle(h);
      if (n == came || graph.on(d.edge_handle(h)) || d.is_boundary(d.edge_handle(h))) continue;
      if (!(OpenMesh::dot(d.point(n) - d.point(at), direction) > 0)) continue;
      const double here = field.on_edge(at.idx(), n.idx(), 0.5);
      if (!best.is_valid() || here > height) best = h, height = here;
    }
    if (!best.is_valid()) break;
    walk.steps.push_back(best);
    came = at;
    at = d.to_vertex_handle(best);
    if (graph.degree(at) > 0) {
      walk.reached = true;
      break;
    }
  }
  return walk;
}
}  // namespace

std::size_t close_ridge_gaps(const Mesh& d, const CurvatureField& field,
                             std::vector<std::pair<int, int>>& bones, int max_edges) {
  RidgeGraph graph(d, bones);
  std::size_t added = 0;
  // First the walks that reach the graph, in index order with the graph updated as they join it
  // (deterministic; a gap closed from one end leaves its other end with degree 2, so it is not
  // walked twice).
  std::vector<Walk> open;
  for (auto v : d.vertices()) {
    if (graph.degree(v) != 1) continue;
    Walk walk = walk_crest(d, field, graph, v, max_edges);
    if (walk.reached) {
      for (auto h : walk.steps) added += graph.add(d.edge_handle(h), &bones);
    } else if (!walk.steps.empty()) {
      open.push_back(std::move(walk));
    }
  }
  // Then the junctions no chain reaches: a vertex where two or more of the other walks meet (the
  // creases of a cube's corner turn by 90 degrees there, which no single walk does). Each walk
  // joins at most once, at its first such vertex.
  std::map<int, std::vector<std::pair<std::size_t, std::size_t>>> visits;  // vertex: (walk, steps)
  for (std::size_t w = 0; w < open.size(); ++w)
    for (std::size_t k = 0; k < open[w].steps.size(); ++k)
      visits[d.to_vertex_handle(open[w].steps[k]).idx()].emplace_back(w, k + 1);
  std::vector<char> joined(open.size(), 0);
  for (const auto& [vertex, walks] : visits) {
    std::vector<std::pair<std::size_t, std::size_t>> fresh;
    for (const auto& wk : walks)
      if (!joined[wk.first]) fresh.push_back(wk);
    if (fresh.size() < 2) continue;
    for (const auto& [w, n] : fresh) {
      joined[w] = 1;
      for (std::size_t k = 0; k < n; ++k)
        added += graph.add(d.edge_handle(open[w].steps[k]), &bones);
    }
  }
  spdlog::debug("ridge closing: {} gap edges, {} walks left open", added,
                open.size() - std::count(joined.begin(), joined.end(), 1));
  return added;
}

}  // namespace dynremesh
