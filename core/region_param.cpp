#include "core/region_param.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/geometry.h"

namespace dynremesh {

namespace {

struct Patch {
  const std::vector<int>& vertices;  // D vertex ids, sorted
  const std::vector<std::array<int, 3>>& corners;
  const std::vector<int>& loop;
};

// The region's boundary projected to its fitting plane (area-weighted mean normal), oriented so
// that counter-clockwise faces stay counter-clockwise.
void project_boundary(const Domain& d, const Patch& p, std::vector<Vec2>& uv) {
  Vec3 n(0, 0, 0), center(0, 0, 0);
  double area = 0;
  for (const auto& c : p.corners) {
    const Vec3 a = d.point(p.vertices[c[0]]), b = d.point(p.vertices[c[1]]),
               e = d.point(p.vertices[c[2]]);
    const Vec3 fn = triangle_normal_unnormalized(a, b, e);
    n += fn;
    center += (a + b + e) / 3.0 * (0.5 * fn.norm());
    area += 0.5 * fn.norm();
  }
  if (n.norm() > 0) n.normalize();
  if (area > 0) center /= area;
  Vec3 e1 = OpenMesh::cross(n, std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0));
  if (e1.norm() > 0) e1.normalize();
  const Vec3 e2 = OpenMesh::cross(n, e1);
  for (int v : p.loop) {
    const Vec3 x = d.point(p.vertices[v]) - center;
    uv[v] = Vec2(OpenMesh::dot(x, e1), OpenMesh::dot(x, e2));
  }
}

// The boundary on a circle by chord length, counter-clockwise.
void circle_boundary(const Domain& d, const Patch& p, std::vector<Vec2>& uv) {
  std::vector<double> cumulative{0.0};
  for (std::size_t i = 0; i < p.loop.size(); ++i) {
    const Vec3& a = d.point(p.vertices[p.loop[i]]);
    const Vec3& b = d.point(p.vertices[p.loop[(i + 1) % p.loop.size()]]);
    cumulative.push_back(cumulative.back() + (b - a).norm());
  }
  const double total = std::max(cumulative.back(), 1e-300);
  const double radius = total / (2 * M_PI);
  for (std::size_t i = 0; i < p.loop.size(); ++i) {
    const double phi = 2 * M_PI * cumulative[i] / total;
    uv[p.loop[i]] = Vec2(radius * std::cos(phi), radius * std::sin(phi));
  }
}

// The interior at the umbrella's fixed point: sum_j w_j (u_j - u_i) = 0 for every interior i,
// the boundary held. Not symmetric (w depends on the neighbour), hence LU.
bool solve_interior(const Patch& p, const VertexWeight& weight, std::vector<Vec2>& uv) {
  const int n = static_cast<int>(p.vertices.size());
  std::vector<char> fixed(n, 0);
  for (int v : p.loop) fixed[v] = 1;
  std::vector<int> row(n, -1);
  int rows = 0;
  for (int v = 0; v < n; ++v)
    if (!fixed[v]) row[v] = rows++;
  if (rows == 0) return true;
  std::vector<std::vector<int>> ring(n);
  for (const auto& c : p.corners)
    for (int k = 0; k < 3; ++k) {
      ring[c[k]].push_back(c[(k + 1) % 3]);
      ring[c[k]].push_back(c[(k + 2) % 3]);
    }
  std::vector<double> w(n);
  for (int v = 0; v < n; ++v) w[v] = weight(p.vertices[v]);
  std::vector<Eigen::Triplet<double>> entries;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(rows, 2);
  for (int v = 0; v < n; ++v) {
    if (fixed[v]) continue;
    auto& r = ring[v];
    std::sort(r.begin(), r.end());
    r.erase(std::unique(r.begin(), r.end()), r.end());
    double total = 0;
    for (int j : r) {
      total += w[j];
      if (fixed[j]) {
        rhs(row[v], 0) += w[j] * uv[j][0];
        rhs(row[v], 1) += w[j] * uv[j][1];
      } else {
        entries.emplace_back(row[v], row[j], -w[j]);
      }
    }
    if (!(total > 0)) return false;
    entries.emplace_back(row[v], row[v], total);
  }
  Eigen::SparseMatrix<double> a(rows, rows);
  a.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success) return false;
  const Eigen::MatrixXd x = lu.solve(rhs);
  if (lu.info() != Eigen::Success || !x.allFinite()) return false;
  for (int v = 0; v < n; ++v)
    if (!fixed[v]) uv[v] = Vec2(x(row[v], 0), x(row[v], 1));
  return true;
}

bool folds(const Patch& p, const std::vector<Vec2>& uv) {
  for (const auto& c : p.corners)
    if (!(orient2d(uv[c[0]], uv[c[1]], uv[c[2]]) > 0)) return true;
  return false;
}

}  // namespace

LocalParamPtr build_region_param(const Domain& d, std::span<const int> faces,
                                 const VertexWeight& weight) {
  std::vector<int> sorted(faces.begin(), faces.end());
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    if (sorted[i] < 0 || sorted[i] >= d.num_faces())
      throw InputError("region parameterization: D face " + std::to_string(sorted[i]) +
                       " is out of range [0, " + std::to_string(d.num_faces()) + ")");
    if (i > 0 && sorted[i] == sorted[i - 1])
      throw InputError("region parameterization: D face " + std::to_string(sorted[i]) +
                       " is listed twice");
  }
  auto place = [&](const std::vector<int>& vertices, const std::vector<std::array<int, 3>>& corners,
                   const std::vector<int>& loop, std::vector<Vec2>& uv) {
    const Patch p{vertices, corners, loop};
    project_boundary(d, p, uv);
    if (solve_interior(p, weight, uv) && !folds(p, uv)) return true;
    circle_boundary(d, p, uv);
    return solve_interior(p, weight, uv) && !folds(p, uv);
  };
  LocalParamResult result = build_param_with(d, std::move(sorted), place);
  if (result.status == LocalParamStatus::NotDisk)
    throw InputError("region parameterization: the " + std::to_string(faces.size()) +
                     " faces are not a topological disk");
  if (!result.param)
    throw InputError("region parameterization: the map of the " + std::to_string(faces.size()) +
                     " faces folds even with a circle boundary");
  return result.param;
}

double map_anisotropy(const Domain& d, const LocalParam& map) {
  double weighted = 0, area = 0;
  for (int i = 0; i < map.num_faces(); ++i) {
    Vec2 t[3];
    map.triangle(i, t);
    const auto& c = d.corners(map.domain_face(i));
    // J = E U^-1 maps the plane's edge vectors U to D's E; its singular values are the square
    // roots of the eigenvalues of the 2x2 metric G = J^T J.
    Eigen::Matrix2d u;
    u << t[1][0] - t[0][0], t[2][0] - t[0][0], t[1][1] - t[0][1], t[2][1] - t[0][1];
    if (!(std::abs(u.determinant()) > 0) || !(d.area(map.domain_face(i)) > 0)) continue;
    Eigen::Matrix<double, 3, 2> e;
    for (int k = 0; k < 3; ++k) {
      e(k, 0) = d.point(c[1])[k] - d.point(c[0])[k];
      e(k, 1) = d.point(c[2])[k] - d.point(c[0])[k];
    }
    const Eigen::Matrix<double, 3, 2> j = e * u.inverse();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> metric;
    metric.computeDirect(j.transpose() * j, Eigen::EigenvaluesOnly);
    const double lo = metric.eigenvalues()(0), hi = metric.eigenvalues()(1);  // ascending
    const double ratio = lo > 0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
    weighted += d.area(map.domain_face(i)) * ratio;
    area += d.area(map.domain_face(i));
  }
  return area > 0 ? weighted / area : std::numeric_limits<double>::infinity();
}

LocalParamResult build_region_map(const Domain& d, std::span<const int> faces) {
  if (faces.empty()) return {nullptr, LocalParamStatus::NotDisk};
  if (static_cast<int>(faces.size()) > kMaxRegionMapFaces)
    return {nullptr, LocalParamStatus::TooLarge};
  Vec3 center(0, 0, 0);
  double area = 0;
  for (int f : faces) {
    center += d.centroid(f) * d.area(f);
    area += d.area(f);
  }
  center = area > 0 ? center / area : d.centroid(faces.front());
  LocalParamOptions opt;
  opt.max_faces = kMaxRegionMapFaces;
  opt.dense_index = true;  // every vertex of the region looks its ring up in this one map
  // Every face of the region is both a start (taken first) and required (no disk is accepted
  // before all are in); the growth after them only closes holes and pinches.
  return build_local_param(d, center, faces, faces, {}, opt);
}

}  // namespace dynremesh
