#include "core/twin_creases.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include "core/feature_detection.h"

namespace dynremesh {

namespace {
// A maximal chain of flagged edges between vertices of other than two flagged edges (or a loop).
struct Line {
  std::vector<EdgeHandle> edges;
  std::vector<VertexHandle> vertices;  // in order; a loop does not repeat its start
  double length = 0, mean_dihedral = 0;
  double tolerance() const { return kTwinTolerance * length / edges.size(); }
};

int flagged_degree(const Mesh& d, const std::vector<char>& feature, VertexHandle v) {
  int n = 0;
  for (auto e : d.ve_range(v)) n += feature[e.idx()];
  return n;
}

VertexHandle other_end(const Mesh& d, EdgeHandle e, VertexHandle v) {
  const auto h = d.halfedge_handle(e, 0);
  return d.from_vertex_handle(h) == v ? d.to_vertex_handle(h) : d.from_vertex_handle(h);
}

// The line that leaves `start` along `first`, marking its edges in `used`.
Line walk_line(const Mesh& d, const std::vector<char>& feature, std::vector<char>& used,
               VertexHandle start, EdgeHandle first) {
  Line line;
  line.vertices.push_back(start);
  EdgeHandle e = first;
  for (VertexHandle at = start; e.is_valid();) {
    used[e.idx()] = 1;
    line.edges.push_back(e);
    at = other_end(d, e, at);
    if (at == start || flagged_degree(d, feature, at) != 2) {
      if (at != start) line.vertices.push_back(at);
      break;
    }
    line.vertices.push_back(at);
    EdgeHandle next;
    for (auto n : d.ve_range(at))
      if (feature[n.idx()] && !used[n.idx()]) next = n;
    e = next;
  }
  for (auto x : line.edges) {
    line.length += d.calc_edge_length(x);
    line.mean_dihedral += dihedral_angle_degrees(d, x);
  }
  line.mean_dihedral /= line.edges.size();
  return line;
}

std::vector<Line> feature_lines(const Mesh& d, const std::vector<char>& feature) {
  std::vector<Line> lines;
  std::vector<char> used(d.n_edges(), 0);
  for (auto v : d.vertices()) {
    const int degree = flagged_degree(d, feature, v);
    if (degree == 0 || degree == 2) continue;
    for (auto e : d.ve_range(v))
      if (feature[e.idx()] && !used[e.idx()]) lines.push_back(walk_line(d, feature, used, v, e));
  }
  for (auto e : d.edges())  // what is left are loops of degree-2 vertices
    if (feature[e.idx()] && !used[e.idx()])
      lines.push_back(
          walk_line(d, feature, used, d.from_vertex_handle(d.halfedge_handle(e, 0)), e));
  return lines;
}

double distance_to_edge(const Mesh& d, EdgeHandle e, const Vec3& p) {
  const auto h = d.halfedge_handle(e, 0);
  const Vec3& a = d.point(d.from_vertex_handle(h));
  const Vec3 ab = d.point(d.to_vertex_handle(h)) - a;
  const double t = std::clamp(OpenMesh::dot(p - a, ab) / std::max(ab.sqrnorm(), 1e-300), 0.0, 1.0);
  return (p - (a + ab * t)).norm();
}

// Flagged edges by cell of a uniform grid, through points sampled along each edge at a quarter
// of the cell: a point within half a cell of an edge finds it in its own or a neighbouring cell.
class EdgeGrid {
 public:
  EdgeGrid(const Mesh& d, const std::vector<char>& feature, double cell) : d_(d), cell_(cell) {
    for (auto e : d.edges()) {
      if (!feature[e.idx()]) continue;
      const auto h = d.halfedge_handle(e, 0);
      const Vec3& a = d.point(d.from_vertex_handle(h));
      const Vec3& b = d.point(d.to_vertex_handle(h));
      const int n = 1 + static_cast<int>((b - a).norm() / (0.25 * cell));
      for (int i = 0; i <= n; ++i) {
        auto& list = cells_[key(a + (b - a) * (double(i) / n))];
        if (list.empty() || list.back() != e.idx()) list.push_back(e.idx());
      }
    }
  }

  // Whether a flagged edge for which `keep` holds lies within `radius` (<= half a cell) of p.
  template <class Keep>
  bool any_within(const Vec3& p, double radius, Keep keep) const {
    const auto k = key(p);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == cells_.end()) continue;
          for (int e : it->second)
            if (keep(e) && distance_to_edge(d_, EdgeHandle(e), p) < radius) return true;
        }
    return false;
  }

 private:
  std::array<long, 3> key(const Vec3& p) const {
    return {std::lround(std::floor(p[0] / cell_)), std::lround(std::floor(p[1] / cell_)),
            std::lround(std::floor(p[2] / cell_))};
  }
  const Mesh& d_;
  double cell_;
  std::map<std::array<long, 3>, std::vector<int>> cells_;  // ordered: deterministic
};

// Whether every vertex and edge midpoint of `line` lies near a still-flagged edge of another line.
bool is_twin(const Mesh& d, const Line& line, const std::vector<char>& feature,
             const std::vector<int>& line_of, int self, const EdgeGrid& grid) {
  const double tol = line.tolerance();
  auto other = [&](int e) { return feature[e] && line_of[e] != self; };
  for (auto v : line.vertices)
    if (!grid.any_within(d.point(v), tol, other)) return false;
  for (auto e : line.edges) {
    const auto h = d.halfedge_handle(e, 0);
    const Vec3 mid = (d.point(d.from_vertex_handle(h)) + d.point(d.to_vertex_handle(h))) * 0.5;
    if (!grid.any_within(mid, tol, other)) return false;
  }
  return true;
}
}  // namespace

void merge_twin_creases(const Mesh& d, std::vector<char>& feature) {
  const std::vector<Line> lines = feature_lines(d, feature);
  if (lines.size() < 2) return;
  std::vector<int> line_of(d.n_edges(), -1);
  double max_tol = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    for (auto e : lines[i].edges) line_of[e.idx()] = static_cast<int>(i);
    max_tol = std::max(max_tol, lines[i].tolerance());
  }
  if (!(max_tol > 0)) return;
  const EdgeGrid grid(d, feature, 2 * max_tol);
  std::vector<int> order(lines.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    if (lines[a].mean_dihedral != lines[b].mean_dihedral)
      return lines[a].mean_dihedral < lines[b].mean_dihedral;
    if (lines[a].length != lines[b].length) return lines[a].length < lines[b].length;
    return a > b;
  });
  for (int i : order)
    if (is_twin(d, lines[i], feature, line_of, i, grid))
      for (auto e : lines[i].edges) feature[e.idx()] = 0;
}

}  // namespace dynremesh
