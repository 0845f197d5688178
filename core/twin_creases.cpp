#include "core/twin_creases.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include "core/domain_skeleton.h"
#include "core/feature_detection.h"
#include "core/geometry.h"

namespace dynremesh {

namespace {
// A maximal chain of flagged edges between line ends (see line_end), or a loop.
struct Line {
  std::vector<EdgeHandle> edges;
  std::vector<VertexHandle> vertices;  // in order; a loop does not repeat its start
  double length = 0, mean_dihedral = 0;
  double tolerance() const { return kTwinTolerance * length / edges.size(); }
};

VertexHandle other_end(const Mesh& d, EdgeHandle e, VertexHandle v) {
  const auto h = d.halfedge_handle(e, 0);
  return d.from_vertex_handle(h) == v ? d.to_vertex_handle(h) : d.from_vertex_handle(h);
}

// Where lines end: vertices with other than two flagged edges, and the sharp bends that the
// skeleton makes corners (DomainSkeleton::sharp_bend). Cutting at bends matters: the two creases
// of a bevel often join round the part's corner into one hairpin line, which would only ever be
// near itself.
bool line_end(const Mesh& d, const std::vector<char>& feature, VertexHandle v) {
  if (flagged_degree(d, feature, v) != 2) return true;
  std::array<Vec3, 2> dir;
  int k = 0;
  for (auto h : d.voh_range(v))
    if (feature[d.edge_handle(h).idx()]) dir[k++] = d.point(d.to_vertex_handle(h)) - d.point(v);
  const double len = dir[0].norm() * dir[1].norm();
  return !(len > 0) ||
         OpenMesh::dot(dir[0], dir[1]) / len > std::cos(kCornerBendDegrees * M_PI / 180.0);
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
    if (at == start || line_end(d, feature, at)) {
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
    if (flagged_degree(d, feature, v) == 0 || !line_end(d, feature, v)) continue;
    for (auto e : d.ve_range(v))
      if (feature[e.idx()] && !used[e.idx()]) lines.push_back(walk_line(d, feature, used, v, e));
  }
  for (auto e : d.edges())  // what is left are loops without ends
    if (feature[e.idx()] && !used[e.idx()])
      lines.push_back(
          walk_line(d, feature, used, d.from_vertex_handle(d.halfedge_handle(e, 0)), e));
  return lines;
}

double distance_to_edge(const Mesh& d, EdgeHandle e, const Vec3& p) {
  const auto h = d.halfedge_handle(e, 0);
  return distance_to_segment(p, d.point(d.from_vertex_handle(h)), d.point(d.to_vertex_handle(h)));
}

// Flagged edges by cell of a uniform grid, through points sampled along each edge at a quarter
// of the cell: a point within half a cell of an edge finds it in its own or a neighbouring cell.
class EdgeGrid {
 public:
  static constexpr int kMaxSamples = 1024;

  EdgeGrid(const Mesh& d, const std::vector<char>& feature, double cell) : d_(d), cell_(cell) {
    for (auto e : d.edges()) {
      if (!feature[e.idx()]) continue;
      const auto h = d.halfedge_handle(e, 0);
      const Vec3& a = d.point(d.from_vertex_handle(h));
      const Vec3& b = d.point(d.to_vertex_handle(h));
      // At most kMaxSamples per edge: an edge thousands of cells long (a pathological mix of
      // scales) is then sampled more coarsely and may be missed as a neighbour, which only keeps
      // both lines (the safe side), instead of filling memory.
      const double steps = std::min((b - a).norm() / (0.25 * cell), double(kMaxSamples));
      const int n = 1 + static_cast<int>(steps);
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

// Per edge of `line` (a chain, vertices[k] - vertices[k + 1]): whether both ends and the
// midpoint lie near a still-flagged edge of another line.
std::vector<char> covered_edges(const Mesh& d, const Line& line, const std::vector<char>& feature,
                                const std::vector<int>& line_of, int self, const EdgeGrid& grid) {
  const double tol = line.tolerance();
  auto other = [&](int e) { return feature[e] && line_of[e] != self; };
  auto near = [&](const Vec3& p) { return grid.any_within(p, tol, other); };
  const std::size_t n = line.edges.size();
  std::vector<char> vertex_near(line.vertices.size());
  for (std::size_t k = 0; k < line.vertices.size(); ++k)
    vertex_near[k] = near(d.point(line.vertices[k]));
  std::vector<char> covered(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 mid =
        (d.point(line.vertices[k]) + d.point(line.vertices[(k + 1) % line.vertices.size()])) * 0.5;
    covered[k] = vertex_near[k] && vertex_near[(k + 1) % line.vertices.size()] && near(mid);
  }
  return covered;
}

// Joins the cut end u of a line to the other line beside it: the shortest D edge from u to a
// vertex on another line's flagged edge, if shorter than `tol` (a rung across the bevel).
void bridge(const Mesh& d, std::vector<char>& feature, const std::vector<int>& line_of, int self,
            VertexHandle u, double tol) {
  EdgeHandle best;
  double best_length = tol;
  for (auto h : d.voh_range(u)) {
    const auto e = d.edge_handle(h);
    if (feature[e.idx()] || !(d.calc_edge_length(e) < best_length)) continue;
    bool on_other = false;
    for (auto f : d.ve_range(d.to_vertex_handle(h)))
      on_other = on_other || (feature[f.idx()] && line_of[f.idx()] != self);
    if (on_other) best = e, best_length = d.calc_edge_length(e);
  }
  if (best.is_valid()) feature[best.idx()] = 1;
}

// Drops the runs of at least kMinTwinRun covered edges of an open line (where it runs beside
// another one; a line can share part of its length with the other, the two creases of a bevel
// trading which one is sharper along the way) and bridges each cut end that the line continues
// from to the other line.
constexpr std::size_t kMinTwinRun = 2;

void drop_twin_runs(const Mesh& d, const Line& line, const std::vector<char>& covered,
                    std::vector<char>& feature, const std::vector<int>& line_of, int self) {
  const std::size_t n = line.edges.size();
  for (std::size_t s = 0; s < n;) {
    if (!covered[s]) {
      ++s;
      continue;
    }
    std::size_t t = s;
    while (t < n && covered[t]) ++t;
    if (t - s >= kMinTwinRun) {
      for (std::size_t k = s; k < t; ++k) feature[line.edges[k].idx()] = 0;
      if (s > 0) bridge(d, feature, line_of, self, line.vertices[s], line.tolerance());
      if (t < n) bridge(d, feature, line_of, self, line.vertices[t], line.tolerance());
    }
    s = t;
  }
}
}  // namespace

int flagged_degree(const Mesh& d, const std::vector<char>& feature, VertexHandle v) {
  int n = 0;
  for (auto e : d.ve_range(v)) n += feature[e.idx()];
  return n;
}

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
  for (int i : order) {
    const Line& line = lines[i];
    const std::vector<char> covered = covered_edges(d, line, feature, line_of, i, grid);
    const bool loop = line.vertices.size() == line.edges.size();
    if (std::all_of(covered.begin(), covered.end(), [](char c) { return c != 0; }))
      for (auto e : line.edges) feature[e.idx()] = 0;
    else if (!loop)
      drop_twin_runs(d, line, covered, feature, line_of, i);
  }
}

}  // namespace dynremesh
