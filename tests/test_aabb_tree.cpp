// AabbTree against brute force, and closest_point_on_triangle in each of its 7 Voronoi regions.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "core/aabb_tree.h"

namespace dynremesh {
namespace {

void expect_near(const Vec3& actual, const Vec3& expected, double tol = 1e-12) {
  EXPECT_NEAR(actual[0], expected[0], tol);
  EXPECT_NEAR(actual[1], expected[1], tol);
  EXPECT_NEAR(actual[2], expected[2], tol);
}

// Triangle in the z = 0 plane: a = origin, b on x, c on y.
const Vec3 kA(0, 0, 0), kB(2, 0, 0), kC(0, 2, 0);

TEST(ClosestPointOnTriangle, VertexRegions) {
  expect_near(closest_point_on_triangle(Vec3(-1, -1, 3), kA, kB, kC), kA);
  expect_near(closest_point_on_triangle(Vec3(3, -0.5, -1), kA, kB, kC), kB);
  expect_near(closest_point_on_triangle(Vec3(-0.5, 3, 2), kA, kB, kC), kC);
}

TEST(ClosestPointOnTriangle, EdgeRegions) {
  expect_near(closest_point_on_triangle(Vec3(1, -1, 1), kA, kB, kC), Vec3(1, 0, 0));      // AB
  expect_near(closest_point_on_triangle(Vec3(-1, 1.5, 0), kA, kB, kC), Vec3(0, 1.5, 0));  // AC
  expect_near(closest_point_on_triangle(Vec3(2, 2, 5), kA, kB, kC), Vec3(1, 1, 0));       // BC
}

TEST(ClosestPointOnTriangle, FaceRegion) {
  expect_near(closest_point_on_triangle(Vec3(0.5, 0.25, -7), kA, kB, kC), Vec3(0.5, 0.25, 0));
  // On the triangle itself.
  expect_near(closest_point_on_triangle(Vec3(0.5, 0.5, 0), kA, kB, kC), Vec3(0.5, 0.5, 0));
}

TEST(ClosestPointOnTriangle, DegenerateTrianglesGiveFinitePoints) {
  // Collinear corners: the closest point is on the segment from (0,0,0) to (2,0,0).
  const Vec3 p = closest_point_on_triangle(Vec3(1.5, 1, 1), kA, Vec3(1, 0, 0), kB);
  expect_near(p, Vec3(1.5, 0, 0));
  // All corners equal.
  expect_near(closest_point_on_triangle(Vec3(1, 2, 3), kB, kB, kB), kB);
  // Two corners equal.
  expect_near(closest_point_on_triangle(Vec3(1, 1, 0), kA, kA, kB), Vec3(1, 0, 0));
}

// A triangle soup: every face has its own three random corners; a few are degenerate.
Mesh random_soup(std::uint64_t seed, int n_faces) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> coord(-1.0, 1.0);
  std::uniform_real_distribution<double> offset(-0.2, 0.2);
  Mesh mesh;
  for (int i = 0; i < n_faces; ++i) {
    const Vec3 center(coord(rng), coord(rng), coord(rng));
    Vec3 p[3];
    for (auto& q : p) q = center + Vec3(offset(rng), offset(rng), offset(rng));
    if (i % 17 == 0) p[2] = 0.5 * (p[0] + p[1]);  // collinear
    if (i % 23 == 0) p[1] = p[0];                 // repeated corner
    const auto a = mesh.add_vertex(p[0]);
    const auto b = mesh.add_vertex(p[1]);
    const auto c = mesh.add_vertex(p[2]);
    mesh.add_face(a, b, c);
  }
  return mesh;
}

AabbTree::Hit brute_force_closest(const Mesh& mesh, const Vec3& q) {
  AabbTree::Hit best;
  for (const auto f : mesh.faces()) {
    auto it = mesh.cfv_begin(f);
    const Vec3 a = mesh.point(*it++);
    const Vec3 b = mesh.point(*it++);
    const Vec3 c = mesh.point(*it);
    const Vec3 p = closest_point_on_triangle(q, a, b, c);
    const double d2 = (p - q).sqrnorm();
    if (d2 < best.sqr_distance) best = {f, p, d2};
  }
  return best;
}

TEST(AabbTree, MatchesBruteForceOnRandomSoups) {
  for (std::uint64_t seed : {1u, 2u, 3u, 42u, 1234u}) {
    Mesh mesh = random_soup(seed, 300 + 37 * static_cast<int>(seed % 11));
    const AabbTree tree(mesh);
    ASSERT_EQ(tree.size(), mesh.n_faces());
    std::mt19937_64 rng(seed + 1000);
    std::uniform_real_distribution<double> coord(-2.0, 2.0);
    for (int i = 0; i < 500; ++i) {
      const Vec3 q(coord(rng), coord(rng), coord(rng));
      const auto hit = tree.closest_point(q);
      const auto expected = brute_force_closest(mesh, q);
      ASSERT_TRUE(hit.face.is_valid());
      EXPECT_NEAR(hit.sqr_distance, expected.sqr_distance, 1e-12) << "seed " << seed;
      EXPECT_NEAR((hit.point - q).sqrnorm(), hit.sqr_distance, 1e-12);
      // The reported face really has the reported point as its closest point.
      auto it = mesh.cfv_begin(hit.face);
      const Vec3 a = mesh.point(*it++);
      const Vec3 b = mesh.point(*it++);
      const Vec3 c = mesh.point(*it);
      expect_near(closest_point_on_triangle(q, a, b, c), hit.point);
    }
  }
}

// A tree refitted after the vertices moved answers as brute force on the moved mesh does, and its
// root box is the moved mesh's. The moves are large (each vertex up to 0.5 in each axis on a soup
// in [-1, 1]^3), so a tree still fitted to the old corners would answer wrongly.
TEST(AabbTree, RefitAfterVerticesMovedMatchesBruteForce) {
  Mesh mesh = random_soup(5, 400);
  AabbTree tree(mesh);
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<double> shift(-0.5, 0.5), coord(-2.0, 2.0);
  for (auto v : mesh.vertices())
    mesh.set_point(v, mesh.point(v) + Vec3(shift(rng), shift(rng), shift(rng)));
  tree.refit(mesh);
  Box3 moved;
  for (auto v : mesh.vertices()) moved.add(mesh.point(v));
  EXPECT_EQ(tree.bounds().min, moved.min);
  EXPECT_EQ(tree.bounds().max, moved.max);
  for (int i = 0; i < 500; ++i) {
    const Vec3 q(coord(rng), coord(rng), coord(rng));
    const auto hit = tree.closest_point(q);
    ASSERT_TRUE(hit.face.is_valid());
    EXPECT_NEAR(hit.sqr_distance, brute_force_closest(mesh, q).sqr_distance, 1e-12) << i;
    auto it = mesh.cfv_begin(hit.face);
    const Vec3 a = mesh.point(*it++);
    const Vec3 b = mesh.point(*it++);
    const Vec3 c = mesh.point(*it);
    expect_near(closest_point_on_triangle(q, a, b, c), hit.point);
  }
}

TEST(AabbTree, SkipsDeletedFaces) {
  Mesh mesh = random_soup(7, 200);
  mesh.request_face_status();
  int deleted = 0;
  for (const auto f : mesh.faces())
    if (f.idx() % 3 == 0) {
      mesh.delete_face(f, false);
      ++deleted;
    }
  const AabbTree tree(mesh);
  EXPECT_EQ(tree.size(), mesh.n_faces() - deleted);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> coord(-2.0, 2.0);
  for (int i = 0; i < 300; ++i) {
    const Vec3 q(coord(rng), coord(rng), coord(rng));
    const auto hit = tree.closest_point(q);
    EXPECT_FALSE(mesh.status(hit.face).deleted());
    EXPECT_NEAR(hit.sqr_distance, brute_force_closest(mesh, q).sqr_distance, 1e-12);
  }
}

TEST(AabbTree, EmptyMesh) {
  const Mesh mesh;
  const AabbTree tree(mesh);
  const auto hit = tree.closest_point(Vec3(0, 0, 0));
  EXPECT_FALSE(hit.face.is_valid());
  EXPECT_TRUE(std::isinf(hit.sqr_distance));
  std::vector<FaceHandle> out;
  Box3 box;
  box.add(Vec3(0, 0, 0));
  tree.faces_overlapping(box, out);
  EXPECT_TRUE(out.empty());
}

TEST(AabbTree, FacesOverlappingMatchesBruteForce) {
  const Mesh mesh = random_soup(5, 400);
  const AabbTree tree(mesh);
  Box3 query;
  query.add(Vec3(-0.3, -0.4, -0.2));
  query.add(Vec3(0.2, 0.3, 0.5));
  std::vector<FaceHandle> found;
  tree.faces_overlapping(query, found);
  std::vector<int> got, expected;
  for (auto f : found) got.push_back(f.idx());
  for (const auto f : mesh.faces()) {
    Box3 b;
    for (const auto v : mesh.fv_range(f)) b.add(mesh.point(v));
    if (b.overlaps(query)) expected.push_back(f.idx());
  }
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, expected);
  EXPECT_FALSE(expected.empty());
}

}  // namespace
}  // namespace dynremesh
