#include "core/shape_preserving.h"

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <cmath>

#include "core/profile_lu.h"

namespace dynremesh {

namespace {

double angle_between(const Vec3& a, const Vec3& b) {
  const double c = OpenMesh::dot(a, b) / std::max(1e-300, a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Neighbours of every vertex in counter-clockwise order, for interior vertices only (an empty
// list for boundary vertices or when the fan does not close).
std::vector<std::vector<int>> ordered_rings(int n, const std::vector<std::array<int, 3>>& faces,
                                            const std::vector<char>& boundary) {
  // next[v] maps neighbour j to the following neighbour k for each face (v, j, k).
  std::vector<std::vector<std::pair<int, int>>> next(n);
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) next[f[k]].push_back({f[(k + 1) % 3], f[(k + 2) % 3]});
  std::vector<std::vector<int>> rings(n);
  for (int v = 0; v < n; ++v) {
    if (boundary[v] || next[v].empty()) continue;
    auto& ring = rings[v];
    int j = next[v].front().first;
    for (std::size_t step = 0; step <= next[v].size(); ++step) {
      ring.push_back(j);
      int k = -1;
      for (const auto& [a, b] : next[v])
        if (a == j) k = b;
      if (k < 0) {
        ring.clear();
        break;
      }
      j = k;
      if (j == ring.front()) break;
    }
    if (ring.size() != next[v].size()) ring.clear();
  }
  return rings;
}

}  // namespace

std::vector<double> shape_preserving_weights(const Vec3& p, const std::vector<Vec3>& ring) {
  const int d = static_cast<int>(ring.size());
  // Geodesic polar map: lengths kept, angles scaled to sum to 2*pi.
  std::vector<double> angles(d);
  double total = 0;
  for (int j = 0; j < d; ++j) {
    angles[j] = angle_between(ring[j] - p, ring[(j + 1) % d] - p);
    total += angles[j];
  }
  std::vector<Vec2> q(d);
  double phi = 0;
  for (int j = 0; j < d; ++j) {
    const double r = (ring[j] - p).norm();
    q[j] = Vec2(r * std::cos(phi), r * std::sin(phi));
    phi += angles[j] * 2.0 * M_PI / std::max(total, 1e-300);
  }
  // For each neighbour l, the origin lies in a triangle (q_l, q_r, q_r+1); average the
  // barycentric coordinates over all l.
  std::vector<double> w(d, 0.0);
  const Vec2 origin(0, 0);
  for (int l = 0; l < d; ++l) {
    for (int r = 0; r < d; ++r) {
      const int r1 = (r + 1) % d;
      if (r == l || r1 == l) continue;
      const double area = orient2d(q[l], q[r], q[r1]);
      if (std::abs(area) < 1e-300) continue;
      const Eigen::Vector3d b = barycentric2d(origin, q[l], q[r], q[r1]);
      if (b.minCoeff() >= -1e-12) {
        w[l] += b[0];
        w[r] += b[1];
        w[r1] += b[2];
        break;
      }
    }
  }
  double sum = 0;
  for (double x : w) sum += x;
  if (sum <= 0) return std::vector<double>(d, 1.0 / d);  // fully degenerate ring: uniform
  for (double& x : w) x /= sum;
  return w;
}

bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv) {
  const int n = static_cast<int>(positions.size());
  const auto rings = ordered_rings(n, faces, boundary);
  std::vector<int> unknown(n, -1);
  int m = 0;
  for (int v = 0; v < n; ++v)
    if (!boundary[v]) {
      if (rings[v].empty()) return false;  // an interior vertex whose fan does not close
      unknown[v] = m++;
    }
  if (m == 0) return true;

  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m, 2);
  for (int v = 0; v < n; ++v) {
    if (unknown[v] < 0) continue;
    std::vector<Vec3> ring;
    for (int j : rings[v]) ring.push_back(positions[j]);
    const auto w = shape_preserving_weights(positions[v], ring);
    triplets.emplace_back(unknown[v], unknown[v], 1.0);
    for (std::size_t j = 0; j < ring.size(); ++j) {
      const int u = rings[v][j];
      if (unknown[u] >= 0) {
        triplets.emplace_back(unknown[v], unknown[u], -w[j]);
      } else {
        rhs(unknown[v], 0) += w[j] * uv[u].x();
        rhs(unknown[v], 1) += w[j] * uv[u].y();
      }
    }
  }
  Eigen::SparseMatrix<double> a(m, m);
  a.setFromTriplets(triplets.begin(), triplets.end());
  // I - W of convex weights is an M-matrix: eliminated without pivoting in an RCM profile
  // (profile_lu.h), several times faster than a general sparse LU at local-map sizes and than
  // the dense LU below 200 unknowns. The pivoting LU stays as the fallback.
  Eigen::MatrixXd x;
  ProfileLu profile;
  if (profile.factor(a)) {
    x = profile.solve(rhs);
  } else {
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(a);
    if (lu.info() != Eigen::Success) return false;
    x = lu.solve(rhs);
  }
  if (!x.allFinite()) return false;
  for (int v = 0; v < n; ++v)
    if (unknown[v] >= 0) uv[v] = Vec2(x(unknown[v], 0), x(unknown[v], 1));
  return true;
}

}  // namespace dynremesh
