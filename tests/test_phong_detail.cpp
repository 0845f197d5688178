// The Phong normal field base point (thesis Appendix B) against a brute-force search, and the
// neighbour walk on a mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/domain.h"
#include "core/phong_detail.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

struct Case {
  PhongTriangle t;
  Vec3 p;
};

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  Vec3 v(g(rng), g(rng), g(rng));
  return v / v.norm();
}

// A random non-degenerate triangle (smallest angle >= 20 deg), vertex normals tilted from the
// face normal by up to `max_tilt_deg`, and p = q + h N(q) for q inside the triangle and |h| up
// to `max_height` times the longest edge: the thesis' setting (a smooth base, a base point with
// positive coordinates) when the tilt and height are moderate.
Case random_case(std::mt19937& rng, double max_tilt_deg, double max_height) {
  std::uniform_real_distribution<double> unit(0, 1);
  Case c;
  for (;;) {
    for (auto& x : c.t.p) x = Vec3(unit(rng), unit(rng), unit(rng));
    double min_angle = 1e9;
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = c.t.p[(k + 1) % 3] - c.t.p[k], w = c.t.p[(k + 2) % 3] - c.t.p[k];
      min_angle = std::min(min_angle, std::acos(OpenMesh::dot(u, w) / (u.norm() * w.norm())));
    }
    if (min_angle >= 20 * M_PI / 180) break;
  }
  Vec3 face = OpenMesh::cross(c.t.p[1] - c.t.p[0], c.t.p[2] - c.t.p[0]);
  face /= face.norm();
  for (auto& n : c.t.n) {
    Vec3 axis = OpenMesh::cross(face, random_unit(rng));
    axis /= axis.norm();
    const double tilt = unit(rng) * max_tilt_deg * M_PI / 180;
    n = std::cos(tilt) * face + std::sin(tilt) * OpenMesh::cross(axis, face);
  }
  double a = unit(rng), b = unit(rng);
  if (a + b > 1) a = 1 - a, b = 1 - b;
  double longest = 0;
  for (int k = 0; k < 3; ++k) longest = std::max(longest, (c.t.p[k] - c.t.p[(k + 1) % 3]).norm());
  const double h = (2 * unit(rng) - 1) * max_height * longest;
  c.p = phong_point(c.t, a, b, h);
  return c;
}

// |F(u, v)| / |N(u, v)|: zero exactly where p - q is parallel to the blended normal.
double residual(const Case& c, double u, double v) {
  const PhongTriangle& t = c.t;
  const Vec3 q = u * t.p[0] + v * t.p[1] + (1 - u - v) * t.p[2];
  const Vec3 n = u * t.n[0] + v * t.n[1] + (1 - u - v) * t.n[2];
  return OpenMesh::cross(c.p - q, n).norm() / n.norm();
}

// Brute force: the minimum of the residual over a 200 x 200 grid of the triangle, then zooming
// in around the best sample until the grid step is below 1e-15.
std::pair<double, double> brute_force_base(const Case& c) {
  double bu = 1.0 / 3, bv = 1.0 / 3, best = residual(c, bu, bv);
  const int n = 200;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double r = residual(c, double(i) / n, double(j) / n);
      if (r < best) best = r, bu = double(i) / n, bv = double(j) / n;
    }
  for (double step = 1.0 / n; step > 1e-15; step /= 5) {
    const double cu = bu, cv = bv;
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) {
        const double u = cu + i * step / 5, v = cv + j * step / 5;
        const double r = residual(c, u, v);
        if (r < best) best = r, bu = u, bv = v;
      }
  }
  return {bu, bv};
}

// Share of random cases where Newton (at most 7 iterations) lands within 1e-10 of the brute
// force base point and reproduces p to 1e-10.
double converged_share(double max_tilt_deg, double max_height, int cases) {
  std::mt19937 rng(20261214);
  int ok = 0;
  for (int k = 0; k < cases; ++k) {
    const Case c = random_case(rng, max_tilt_deg, max_height);
    const PhongBase b = solve_phong_base(c.t, c.p, {7, 1e-10});
    const auto [u, v] = brute_force_base(c);
    const double error = std::abs(b.alpha - u) + std::abs(b.beta - v);
    const double fit = (phong_point(c.t, b.alpha, b.beta, b.h) - c.p).norm();
    if (b.converged && b.iterations <= 7 && error < 1e-10 && fit < 1e-10) ++ok;
  }
  return 100.0 * ok / cases;
}

TEST(PhongDetail, NewtonMatchesBruteForceInTheThesisSetting) {
  // Smooth base: vertex normals within 30 deg of the face normal, |h| up to 0.3 edge.
  const double smooth = converged_share(30, 0.3, 400);
  // Harder: normals up to 60 deg, |h| up to one edge (outside what the thesis claims).
  const double hard = converged_share(60, 1.0, 400);
  std::printf(
      "Phong base point, Newton <= 7 iterations to 1e-10 vs brute force: %.1f %% "
      "(tilt <= 30 deg, |h| <= 0.3 edge), %.1f %% (tilt <= 60 deg, |h| <= 1 edge)\n",
      smooth, hard);
  EXPECT_GE(smooth, 95.0);
}

TEST(PhongDetail, FlatTriangleWithFaceNormalsIsOrthogonalProjection) {
  PhongTriangle t{{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)},
                  {Vec3(0, 0, 1), Vec3(0, 0, 1), Vec3(0, 0, 1)}};
  const PhongBase b = solve_phong_base(t, Vec3(0.2, 0.3, 0.7));
  EXPECT_TRUE(b.converged);
  EXPECT_NEAR(b.alpha, 0.5, 1e-12);  // weight of a = (0, 0, 0)
  EXPECT_NEAR(b.beta, 0.2, 1e-12);   // weight of b = (1, 0, 0)
  EXPECT_NEAR(b.h, 0.7, 1e-12);
}

// Points off a sphere, searched from a face several triangles away: the walk ends in a face with
// non-negative coordinates whose Phong point is p.
TEST(PhongDetail, NeighbourWalkFindsTheBaseTriangleOnAMesh) {
  const Domain d(test::sphere(3));
  const int nv = static_cast<int>(d.mesh().n_vertices());
  std::vector<Vec3> positions(nv), normals(nv);
  std::vector<int> all(nv);
  for (int v = 0; v < nv; ++v) positions[v] = d.point(v), all[v] = v;
  update_vertex_normals(d, positions, all, normals);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> height(-0.05, 0.05);
  int walked = 0;
  for (int k = 0; k < 200; ++k) {
    const Vec3 dir = random_unit(rng);
    const Vec3 p = dir * (1 + height(rng));
    int nearest = 0;
    for (int f = 1; f < d.num_faces(); ++f)
      if ((d.centroid(f) - p).sqrnorm() < (d.centroid(nearest) - p).sqrnorm()) nearest = f;
    const int start = d.neighbor(d.neighbor(d.neighbor(nearest, 0), 1), 2);
    const PhongCoord c = locate_phong_base(d, positions, normals, start, p);
    walked += c.face != start;
    EXPECT_GE(std::min({c.alpha, c.beta, 1 - c.alpha - c.beta}), -1e-12) << "point " << k;
    EXPECT_LE((reconstruct(d, positions, normals, c) - p).norm(), 1e-10) << "point " << k;
  }
  EXPECT_GT(walked, 100);  // the walk did the work, not the start face
}

}  // namespace
}  // namespace dynremesh
