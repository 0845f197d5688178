#include "core/phong_detail.h"

#include <algorithm>
#include <cmath>

namespace dynremesh {

namespace {
constexpr double kInsideSlack = 1e-12;  // barycentric round-off still counted as inside
constexpr int kMaxWalk = 32;

// Minimum of the three coordinates, with non-converged solutions ranked below every converged
// one: far from the triangle the quadratic F can have no root and Newton wanders.
double rank(const PhongBase& b) { return b.converged ? b.min_coordinate() : -1e300; }
}  // namespace

double PhongBase::min_coordinate() const { return std::min({alpha, beta, gamma()}); }

PhongBase solve_phong_base(const PhongTriangle& t, const Vec3& p,
                           const PhongSolveOptions& options) {
  const Vec3& a = t.p[0];
  const Vec3& b = t.p[1];
  const Vec3& c = t.p[2];
  const Vec3 e1 = a - c, e2 = b - c;                      // dq/du, dq/dv
  const Vec3 d1 = t.n[0] - t.n[2], d2 = t.n[1] - t.n[2];  // dN/du, dN/dv
  PhongBase r;
  double u = 1.0 / 3, v = 1.0 / 3;
  for (int k = 0; k < options.max_iterations; ++k) {
    const Vec3 rest = p - c - u * e1 - v * e2;  // p - q
    const Vec3 n = t.n[2] + u * d1 + v * d2;
    const Vec3 f = OpenMesh::cross(rest, n);
    const Vec3 fu = OpenMesh::cross(-e1, n) + OpenMesh::cross(rest, d1);
    const Vec3 fv = OpenMesh::cross(-e2, n) + OpenMesh::cross(rest, d2);
    const double uu = OpenMesh::dot(fu, fu), uv = OpenMesh::dot(fu, fv), vv = OpenMesh::dot(fv, fv);
    const double uf = OpenMesh::dot(fu, f), vf = OpenMesh::dot(fv, f);
    const double s = uu * vv - uv * uv;
    r.iterations = k + 1;
    if (!(std::abs(s) > 0)) break;  // degenerate: F is flat here (or p is on the triangle)
    const double du = (uv * vf - vv * uf) / s;
    const double dv = (uv * uf - uu * vf) / s;
    u += du;
    v += dv;
    if (std::abs(du) + std::abs(dv) <= options.tolerance) {
      r.converged = true;
      break;
    }
  }
  r.alpha = u;
  r.beta = v;
  const Vec3 q = u * a + v * b + (1 - u - v) * c;
  const Vec3 n = u * t.n[0] + v * t.n[1] + (1 - u - v) * t.n[2];
  const double nn = OpenMesh::dot(n, n);
  r.h = nn > 0 ? OpenMesh::dot(p - q, n) / nn : 0.0;
  if (!r.converged) {
    // A point on the triangle itself makes F vanish with a singular Jacobian in the last step;
    // accept the iterate when it reproduces p.
    const double scale = std::max({(a - c).norm(), (b - c).norm(), 1e-300});
    r.converged = (q + r.h * n - p).norm() <= 1e-12 * scale;
  }
  return r;
}

Vec3 phong_point(const PhongTriangle& t, double alpha, double beta, double h) {
  const double gamma = 1 - alpha - beta;
  const Vec3 q = alpha * t.p[0] + beta * t.p[1] + gamma * t.p[2];
  const Vec3 n = alpha * t.n[0] + beta * t.n[1] + gamma * t.n[2];
  return q + h * n;
}

PhongTriangle phong_triangle(const Domain& topology, const std::vector<Vec3>& positions,
                             const std::vector<Vec3>& normals, int face) {
  const auto& c = topology.corners(face);
  return {{positions[c[0]], positions[c[1]], positions[c[2]]},
          {normals[c[0]], normals[c[1]], normals[c[2]]}};
}

PhongCoord locate_phong_base(const Domain& topology, const std::vector<Vec3>& positions,
                             const std::vector<Vec3>& normals, int start_face, const Vec3& p) {
  PhongCoord best;
  double best_rank = -1e301;
  std::vector<int> visited;
  int face = start_face;
  for (int step = 0; step < kMaxWalk && face >= 0; ++step) {
    if (std::find(visited.begin(), visited.end(), face) != visited.end()) break;
    visited.push_back(face);
    const PhongBase b = solve_phong_base(phong_triangle(topology, positions, normals, face), p);
    if (rank(b) > best_rank) {
      best_rank = rank(b);
      best = {face, b.alpha, b.beta, b.h};
    }
    if (b.converged && b.min_coordinate() >= -kInsideSlack) break;
    // Corner k has coordinate coords[k]; the edge opposite corner k is (k+1, k+2), which the
    // Domain stores as neighbour k+1.
    const double coords[3] = {b.alpha, b.beta, b.gamma()};
    const int k = static_cast<int>(std::min_element(coords, coords + 3) - coords);
    face = topology.neighbor(face, (k + 1) % 3);
  }
  return best;
}

Vec3 reconstruct(const Domain& topology, const std::vector<Vec3>& positions,
                 const std::vector<Vec3>& normals, const PhongCoord& c) {
  return phong_point(phong_triangle(topology, positions, normals, c.face), c.alpha, c.beta, c.h);
}

void update_vertex_normals(const Domain& topology, const std::vector<Vec3>& positions,
                           const std::vector<int>& vertices, std::vector<Vec3>& normals) {
  for (int v : vertices) {
    Vec3 n(0, 0, 0);
    for (int f : topology.vertex_faces(v)) {
      const auto& c = topology.corners(f);
      n += OpenMesh::cross(positions[c[1]] - positions[c[0]], positions[c[2]] - positions[c[0]]);
    }
    const double len = n.norm();
    normals[v] = len > 0 ? n / len : n;
  }
}

}  // namespace dynremesh
