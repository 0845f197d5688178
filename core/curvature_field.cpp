#include "core/curvature_field.h"

#include <algorithm>
#include <cmath>

#include "core/feature_detection.h"

namespace dynremesh {

namespace {
// Truncation (3.3.1: "low pass filtered by weighted averaging and again truncated"): values below
// the level's mean are cut to zero, so that the gently curved parts of a surface, whose small
// local maxima are discretization noise, neither attract vertices nor make them drift. The cut
// comes from the data, not from a user's threshold.
void truncate(std::vector<double>& level) {
  double sum = 0;
  for (double x : level) sum += x;
  const double mean = level.empty() ? 0 : sum / double(level.size());
  for (double& x : level)
    if (x < mean) x = 0;
}
}  // namespace

int CurvatureField::midpoint(int a, int b) const {
  const Mesh& m = d_.mesh();
  const auto h = m.find_halfedge(VertexHandle(a), VertexHandle(b));
  return static_cast<int>(m.n_vertices()) + m.edge_handle(h).idx();
}

CurvatureField::CurvatureField(const Domain& d, int filter_levels) : d_(d) {
  const Mesh& m = d.mesh();
  // The 1-to-4 refinement as a mesh of its own, for dihedral angles and 1-rings.
  Mesh fine;
  for (auto v : m.vertices()) fine.add_vertex(m.point(v));
  for (auto e : m.edges()) {
    const auto h = m.halfedge_handle(e, 0);
    fine.add_vertex((m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))) * 0.5);
  }
  for (int f = 0; f < d.num_faces(); ++f) {
    const auto& c = d.corners(f);
    const int m01 = midpoint(c[0], c[1]), m12 = midpoint(c[1], c[2]), m20 = midpoint(c[2], c[0]);
    auto add = [&](int a, int b, int x) {
      fine.add_face(VertexHandle(a), VertexHandle(b), VertexHandle(x));
    };
    add(c[0], m01, m20);
    add(m01, c[1], m12);
    add(m20, m12, c[2]);
    add(m01, m12, m20);
  }
  for (auto v : fine.vertices()) points_.push_back(fine.point(v));
  std::vector<double> level(fine.n_vertices(), 0.0);
  for (auto v : fine.vertices())
    for (auto e : fine.ve_range(v)) level[v.idx()] += dihedral_angle_degrees(fine, e) * M_PI / 180;
  truncate(level);
  value_ = level;
  levels_.push_back(level);
  for (int l = 0; l < filter_levels; ++l) {
    std::vector<double> next(level.size(), 0.0);
    for (auto v : fine.vertices()) {
      double sum = level[v.idx()];
      int n = 1;
      for (auto w : fine.vv_range(v)) sum += level[w.idx()], ++n;
      next[v.idx()] = sum / n;
    }
    truncate(next);
    level = std::move(next);
    levels_.push_back(level);
    for (std::size_t i = 0; i < level.size(); ++i) value_[i] = std::max(value_[i], level[i]);
  }
}

void CurvatureField::refined(const LinkPoint& lp, std::array<int, 3>& ids, Vec3& bary) const {
  const auto& c = d_.corners(lp.face);
  const Vec3& b = lp.bary;
  const int m[3] = {midpoint(c[0], c[1]), midpoint(c[1], c[2]), midpoint(c[2], c[0])};
  for (int k = 0; k < 3; ++k) {
    if (b[k] < 0.5) continue;
    // Corner triangle (c_k, m_{k,k+1}, m_{k-1,k}).
    ids = {c[k], m[k], m[(k + 2) % 3]};
    bary = Vec3(2 * b[k] - 1, 2 * b[(k + 1) % 3], 2 * b[(k + 2) % 3]);
    return;
  }
  ids = {m[0], m[1], m[2]};  // the middle triangle (m01, m12, m20)
  bary = Vec3(1 - 2 * b[2], 1 - 2 * b[0], 1 - 2 * b[1]);
}

double CurvatureField::at(const LinkPoint& lp) const {
  std::array<int, 3> ids;
  Vec3 b;
  refined(lp, ids, b);
  return value_[ids[0]] * b[0] + value_[ids[1]] * b[1] + value_[ids[2]] * b[2];
}

bool CurvatureField::persistent_maximum(int v, std::span<const int> others) const {
  for (const auto& level : levels_)
    for (int o : others)
      if (o != v && level[o] >= level[v]) return false;
  return true;
}

bool CurvatureField::persistent_ridge(int a, int b) const {
  const Mesh& m = d_.mesh();
  const auto h = m.find_halfedge(VertexHandle(a), VertexHandle(b));
  if (!h.is_valid() || m.is_boundary(m.edge_handle(h))) return false;
  const int mid = midpoint(a, b);
  const int c = m.to_vertex_handle(m.next_halfedge_handle(h)).idx();
  const int e = m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(h))).idx();
  for (const auto& level : levels_)
    if (!(level[mid] > level[c] && level[mid] > level[e])) return false;
  return true;
}

double CurvatureField::on_edge(int a, int b, double t) const {
  const int mid = midpoint(a, b);
  if (t <= 0.5) return value_[a] + (value_[mid] - value_[a]) * (2 * t);
  return value_[mid] + (value_[b] - value_[mid]) * (2 * t - 1);
}

Vec3 CurvatureField::gradient(const LinkPoint& lp) const {
  std::array<int, 3> ids;
  Vec3 b;
  refined(lp, ids, b);
  const Vec3 &p0 = points_[ids[0]], &p1 = points_[ids[1]], &p2 = points_[ids[2]];
  const Vec3 n = OpenMesh::cross(p1 - p0, p2 - p0);
  const double area2 = n.sqrnorm();
  if (!(area2 > 0)) return Vec3(0, 0, 0);
  // grad = sum f_i (n x e_i) / |n|^2, e_i the edge opposite corner i.
  const Vec3 g = OpenMesh::cross(n, p2 - p1) * value_[ids[0]] +
                 OpenMesh::cross(n, p0 - p2) * value_[ids[1]] +
                 OpenMesh::cross(n, p1 - p0) * value_[ids[2]];
  return g / area2;
}

}  // namespace dynremesh
