// The quality report against hand-computed values and brute force, on meshes built in code.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/aabb_tree.h"
#include "core/quality.h"
#include "core/self_intersections.h"
#include "core/surface_sampling.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

Mesh single_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  Mesh mesh;
  mesh.add_face(mesh.add_vertex(a), mesh.add_vertex(b), mesh.add_vertex(c));
  return mesh;
}

// An n x n grid of unit squares in the z = 0 plane (lifted by `height`), every square split along
// the same diagonal: a regular triangulation where interior vertices have valence 6.
Mesh grid(int n, double spacing = 1.0, double height = 0.0) {
  Mesh mesh;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      v.push_back(mesh.add_vertex(Vec3(i * spacing, j * spacing, height)));
  const auto at = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      mesh.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      mesh.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return mesh;
}

// The same triangles as `mesh`, each with its own three vertices; `flip` reverses one of them.
Mesh soup_of(const Mesh& mesh, int flip = -1) {
  Mesh soup;
  for (const auto f : mesh.faces()) {
    std::vector<VertexHandle> corners;
    for (const auto v : mesh.fv_range(f)) corners.push_back(soup.add_vertex(mesh.point(v)));
    if (f.idx() == flip) std::swap(corners[1], corners[2]);
    soup.add_face(corners);
  }
  return soup;
}

// A regular hexagon around a center vertex: six equilateral triangles.
Mesh hexagon_patch() {
  Mesh mesh;
  const auto center = mesh.add_vertex(Vec3(0, 0, 0));
  std::vector<VertexHandle> ring;
  for (int k = 0; k < 6; ++k)
    ring.push_back(mesh.add_vertex(Vec3(std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0)));
  for (int k = 0; k < 6; ++k) mesh.add_face(center, ring[k], ring[(k + 1) % 6]);
  return mesh;
}

Mesh tetrahedron() {
  Mesh mesh;
  const auto a = mesh.add_vertex(Vec3(0, 0, 0));
  const auto b = mesh.add_vertex(Vec3(1, 0, 0));
  const auto c = mesh.add_vertex(Vec3(0, 1, 0));
  const auto d = mesh.add_vertex(Vec3(0, 0, 1));
  mesh.add_face(a, c, b);
  mesh.add_face(a, b, d);
  mesh.add_face(b, c, d);
  mesh.add_face(c, a, d);
  return mesh;
}

QualityOptions fast_options() {
  QualityOptions o;
  o.min_samples = 2000;
  o.samples_per_diag2 = 2000;
  return o;
}

TEST(TriangleQuality, EquilateralIsOneWithSixtyDegreeAngles) {
  const Mesh mesh = single_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, std::sqrt(3.0) / 2, 0));
  const ElementQuality q = element_quality(mesh, std::nullopt);
  EXPECT_NEAR(q.min_triangle_quality, 1.0, 1e-12);
  EXPECT_NEAR(q.mean_triangle_quality, 1.0, 1e-12);
  EXPECT_NEAR(q.min_angle, 60.0, 1e-10);
  EXPECT_NEAR(q.max_angle, 60.0, 1e-10);
  EXPECT_NEAR(q.mean_min_angle, 60.0, 1e-10);
  EXPECT_EQ(q.percent_min_angle_below_30, 0.0);
  EXPECT_EQ(q.degenerate_faces, 0u);
}

TEST(TriangleQuality, RightIsoscelesByHand) {
  const Mesh mesh = single_triangle(Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0));
  // A = 1/2, sides 1, 1, √2: s = (2 + √2)/2, h = √2.
  const double s = (2.0 + std::sqrt(2.0)) / 2.0;
  const double expected = (6.0 / std::sqrt(3.0)) * 0.5 / (s * std::sqrt(2.0));
  const ElementQuality q = element_quality(mesh, std::nullopt);
  EXPECT_NEAR(q.min_triangle_quality, expected, 1e-12);
  EXPECT_NEAR(q.min_angle, 45.0, 1e-10);
  EXPECT_NEAR(q.max_angle, 90.0, 1e-10);
  EXPECT_NEAR(q.mean_min_angle, 45.0, 1e-10);
}

TEST(TriangleQuality, DegenerateFacesAreCountedWithoutNaN) {
  Mesh mesh;
  const auto a = mesh.add_vertex(Vec3(0, 0, 0));
  const auto b = mesh.add_vertex(Vec3(1, 0, 0));
  const auto c = mesh.add_vertex(Vec3(2, 0, 0));      // collinear with a, b
  const auto d = mesh.add_vertex(Vec3(0.5, 0.1, 0));  // thin: min angle < 30°
  mesh.add_face(a, b, c);
  mesh.add_face(b, a, d);
  const ElementQuality q = element_quality(mesh, 1.0);
  EXPECT_EQ(q.faces, 2u);
  EXPECT_EQ(q.degenerate_faces, 1u);
  EXPECT_EQ(q.min_triangle_quality, 0.0);
  EXPECT_FALSE(std::isnan(q.mean_triangle_quality));
  EXPECT_FALSE(std::isnan(q.min_angle));
  EXPECT_EQ(q.percent_min_angle_below_30, 100.0);  // of the one non-degenerate face
  EXPECT_EQ(triangle_quality(Vec3(1, 1, 1), Vec3(1, 1, 1), Vec3(1, 1, 1)), 0.0);
  // And the whole report on a mesh with a degenerate face is NaN-free.
  const QualityReport r = quality(mesh, mesh, 1.0, fast_options());
  EXPECT_EQ(r.to_json().dump().find("null"), std::string::npos);  // json writes NaN as null
  EXPECT_FALSE(std::isnan(r.hausdorff));
  EXPECT_FALSE(std::isnan(r.mean_normal_deviation));
}

TEST(Valence, HexagonPatch) {
  const ElementQuality q = element_quality(hexagon_patch(), std::nullopt);
  EXPECT_EQ(q.interior_vertices, 1u);
  EXPECT_EQ(q.boundary_vertices, 6u);  // each of valence 3
  EXPECT_EQ(q.percent_interior_valence_6, 100.0);
  EXPECT_EQ(q.percent_boundary_valence_4, 0.0);
  EXPECT_EQ(q.mean_interior_valence_deviation, 0.0);
  EXPECT_NEAR(q.min_triangle_quality, 1.0, 1e-12);
}

TEST(Valence, RegularGrid) {
  // 5 x 5 vertices: 9 interior (valence 6); 12 side vertices (valence 4) and 4 corners (two of
  // valence 3 on the split diagonal, two of valence 2).
  const ElementQuality q = element_quality(grid(4), std::nullopt);
  EXPECT_EQ(q.interior_vertices, 9u);
  EXPECT_EQ(q.boundary_vertices, 16u);
  EXPECT_EQ(q.percent_interior_valence_6, 100.0);
  EXPECT_DOUBLE_EQ(q.percent_boundary_valence_4, 75.0);
}

TEST(EdgeLength, GridAgainstTarget) {
  // 4 x 4 unit squares: 40 axis edges of length 1 and 16 diagonals of length √2.
  const ElementQuality q = element_quality(grid(4), 1.0);
  EXPECT_EQ(q.edges, 56u);
  const double mean = (40.0 + 16.0 * std::sqrt(2.0)) / 56.0;
  EXPECT_NEAR(q.mean_edge_length, mean, 1e-12);
  const double var =
      (40.0 * (1 - mean) * (1 - mean) + 16.0 * (std::sqrt(2.0) - mean) * (std::sqrt(2.0) - mean)) /
      56.0;
  EXPECT_NEAR(q.edge_length_cv, std::sqrt(var) / mean, 1e-12);
  ASSERT_TRUE(q.percent_edges_in_target_band.has_value());
  EXPECT_NEAR(*q.percent_edges_in_target_band, 100.0 * 40.0 / 56.0, 1e-12);  // √2 > 4/3
  EXPECT_FALSE(element_quality(grid(4), std::nullopt).percent_edges_in_target_band.has_value());
}

TEST(Distance, DisplacedSquareHasHausdorffExactlyTheOffset) {
  const Mesh original = grid(1);
  const Mesh result = grid(1, 1.0, 0.1);
  const QualityReport r = quality(original, result, std::nullopt, fast_options());
  EXPECT_NEAR(r.hausdorff, 0.1, 1e-12);
  EXPECT_NEAR(r.rms, 0.1, 1e-12);
  EXPECT_NEAR(r.result_to_original.mean, 0.1, 1e-12);
  EXPECT_NEAR(r.original_to_result.max, 0.1, 1e-12);
  EXPECT_NEAR(r.bbox_diagonal, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(r.to_json()["distance"]["hausdorff_relative"].get<double>(), 0.1 / std::sqrt(2.0),
              1e-12);
  EXPECT_EQ(r.result_to_original.vertex_samples, 4u);
  EXPECT_EQ(r.result_to_original.area_samples, 2000u);
  EXPECT_NEAR(r.mean_normal_deviation, 0.0, 1e-12);
  EXPECT_EQ(r.fold_overs, 0u);
}

// Brute-force one-sided maximum: the same sample points, every face tested.
double brute_force_max_distance(const Mesh& from, const Mesh& to, std::size_t n_samples,
                                std::uint64_t seed) {
  std::vector<Vec3> points = sample_surface(from, n_samples, seed);
  for (const auto v : from.vertices()) points.push_back(from.point(v));
  double worst = 0.0;
  for (const Vec3& p : points) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto f : to.faces()) {
      auto it = to.cfv_begin(f);
      const Vec3 a = to.point(*it++), b = to.point(*it++), c = to.point(*it);
      best = std::min(best, (closest_point_on_triangle(p, a, b, c) - p).sqrnorm());
    }
    worst = std::max(worst, std::sqrt(best));
  }
  return worst;
}

TEST(Distance, HausdorffMatchesBruteForce) {
  // A bumpy grid against a flat one of a different resolution.
  const Mesh bumpy = test::grid(
      6, 3.0, [](double x, double y) { return 0.2 * std::sin(2.0 * x) * std::cos(3.0 * y); });
  const Mesh flat = grid(4, 0.75);
  const QualityOptions options = fast_options();
  const QualityReport r = quality(flat, bumpy, std::nullopt, options);
  const double forward =
      brute_force_max_distance(bumpy, flat, r.result_to_original.area_samples, options.seed);
  const double backward =
      brute_force_max_distance(flat, bumpy, r.original_to_result.area_samples, options.seed);
  EXPECT_NEAR(r.result_to_original.max, forward, 1e-12);
  EXPECT_NEAR(r.original_to_result.max, backward, 1e-12);
  EXPECT_NEAR(r.hausdorff, std::max(forward, backward), 1e-12);
  EXPECT_GT(r.hausdorff, 0.1);
}

TEST(Distance, OneSidedDistanceOnThreadsEqualsOneLoopToTheBit) {
  // Enough points for the queries to be handed to the machine's threads in chunks: the figures
  // must still be those of one loop summing in point order.
  const Mesh bumpy = test::grid(
      20, 2.0, [](double x, double y) { return 0.05 * std::sin(7.0 * x) * std::cos(5.0 * y); });
  const AabbTree tree(bumpy);
  const std::vector<Vec3> points = sample_surface(grid(7, 0.3, 0.02), 200'000, 3);
  const OneSidedDistance d = one_sided_distance(points, tree);
  double max = 0, sum = 0, sum2 = 0;
  for (const Vec3& p : points) {
    const double d2 = tree.closest_point(p).sqr_distance;
    max = std::max(max, std::sqrt(d2));
    sum += std::sqrt(d2);
    sum2 += d2;
  }
  EXPECT_EQ(d.samples, points.size());
  EXPECT_EQ(d.max, max);
  EXPECT_EQ(d.mean, sum / static_cast<double>(points.size()));
  EXPECT_EQ(d.rms, std::sqrt(sum2 / static_cast<double>(points.size())));
  EXPECT_GT(d.max, 0.02);
}

TEST(Sampling, ExactCountProportionalToAreaAndDeterministic) {
  // Two faces, one with 3x the area of the other.
  Mesh mesh;
  const auto a = mesh.add_vertex(Vec3(0, 0, 0));
  const auto b = mesh.add_vertex(Vec3(1, 0, 0));
  const auto c = mesh.add_vertex(Vec3(0, 1, 0));
  const auto d = mesh.add_vertex(Vec3(2, 2, 0));
  mesh.add_face(a, b, c);  // area 1/2
  mesh.add_face(b, d, c);  // area 3/2
  const auto points = sample_surface(mesh, 1000, 7);
  ASSERT_EQ(points.size(), 1000u);
  std::size_t in_first = 0;
  for (const auto& p : points) {
    EXPECT_EQ(p[2], 0.0);
    if (p[0] + p[1] <= 1.0) ++in_first;
  }
  EXPECT_NEAR(static_cast<double>(in_first), 250.0, 1.0);
  EXPECT_EQ(points, sample_surface(mesh, 1000, 7));
  EXPECT_NE(points, sample_surface(mesh, 1000, 8));
}

TEST(FoldOvers, OneFlippedFaceIsOneFold) {
  const Mesh original = grid(3);
  const Mesh result = soup_of(original, /*flip=*/5);
  const QualityReport r = quality(original, result, std::nullopt, fast_options());
  EXPECT_EQ(r.fold_overs, 1u);
  EXPECT_NEAR(r.max_normal_deviation, 180.0, 1e-9);
  // Area-weighted: all 18 faces have the same area.
  EXPECT_NEAR(r.mean_normal_deviation, 180.0 / 18.0, 1e-9);
  EXPECT_EQ(quality(original, soup_of(original), std::nullopt, fast_options()).fold_overs, 0u);
}

TEST(Topology, HoleVersusClosed) {
  const Mesh closed = tetrahedron();
  Mesh open = tetrahedron();
  open.delete_face(FaceHandle(0), false);  // deleted but not garbage-collected
  const TopologySummary tc = topology_summary(closed);
  const TopologySummary to = topology_summary(open);
  EXPECT_EQ(tc.euler_characteristic, 2);
  EXPECT_EQ(tc.boundary_loops, 0u);
  EXPECT_EQ(tc.components, 1u);
  EXPECT_EQ(to.euler_characteristic, 1);
  EXPECT_EQ(to.boundary_loops, 1u);
  EXPECT_EQ(to.components, 1u);
  EXPECT_FALSE(quality(closed, open, std::nullopt, fast_options()).topology_matches);
  EXPECT_TRUE(quality(closed, closed, std::nullopt, fast_options()).topology_matches);
}

TEST(Topology, ComponentsAndDeletedElements) {
  Mesh two = soup_of(grid(1));  // two separate triangles
  EXPECT_EQ(topology_summary(two).components, 2u);
  EXPECT_EQ(topology_summary(two).boundary_loops, 2u);
  EXPECT_EQ(topology_summary(two).euler_characteristic, 2);
  // Deleting a face (and leaving its vertices isolated) gives the figures of the smaller mesh.
  two.delete_face(FaceHandle(1), false);
  const TopologySummary t = topology_summary(two);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.euler_characteristic, 1);
  EXPECT_EQ(t.boundary_loops, 1u);
  const ElementQuality q = element_quality(two, std::nullopt);
  EXPECT_EQ(q.faces, 1u);
  EXPECT_EQ(q.edges, 3u);
  EXPECT_EQ(q.isolated_vertices, 3u);
}

TEST(SelfIntersections, TriangleTriangleCases) {
  const Vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  // Piercing.
  EXPECT_TRUE(triangles_intersect(a, b, c, Vec3(0.5, 0.5, -1), Vec3(0.5, 0.5, 1), Vec3(5, 5, 0.3)));
  // Disjoint, above.
  EXPECT_FALSE(triangles_intersect(a, b, c, Vec3(0, 0, 1), Vec3(1, 0, 1), Vec3(0, 1, 1)));
  // Crossing the plane but outside the triangle.
  EXPECT_FALSE(triangles_intersect(a, b, c, Vec3(3, 3, -1), Vec3(3, 3, 1), Vec3(4, 3, 0)));
  // Coplanar overlapping, and coplanar apart.
  EXPECT_TRUE(triangles_intersect(a, b, c, Vec3(0.5, 0.5, 0), Vec3(3, 0.5, 0), Vec3(0.5, 3, 0)));
  EXPECT_FALSE(triangles_intersect(a, b, c, Vec3(3, 3, 0), Vec3(4, 3, 0), Vec3(3, 4, 0)));
  // Coplanar, one inside the other.
  EXPECT_TRUE(
      triangles_intersect(a, b, c, Vec3(0.1, 0.1, 0), Vec3(0.5, 0.1, 0), Vec3(0.1, 0.5, 0)));
}

TEST(SelfIntersections, CountedOnlyWhenAskedFor) {
  Mesh mesh = grid(2);
  // Add a separate triangle that pierces the grid.
  const auto p = mesh.add_vertex(Vec3(0.7, 0.3, -1));
  const auto q = mesh.add_vertex(Vec3(0.7, 0.3, 1));
  const auto s = mesh.add_vertex(Vec3(5, 5, 0.5));
  mesh.add_face(p, q, s);
  EXPECT_EQ(count_self_intersections(grid(2), AabbTree(grid(2))), 0u);
  EXPECT_GE(count_self_intersections(mesh, AabbTree(mesh)), 1u);

  QualityOptions options = fast_options();
  EXPECT_FALSE(quality(mesh, mesh, std::nullopt, options).result_topology.self_intersections);
  options.self_intersections = true;
  const QualityReport r = quality(grid(2), mesh, std::nullopt, options);
  EXPECT_EQ(r.original_topology.self_intersections, 0u);
  EXPECT_GE(*r.result_topology.self_intersections, 1u);
  EXPECT_TRUE(r.to_json()["topology"]["result"].contains("self_intersections"));
}

TEST(QualityReport, DeterministicAndComplete) {
  Mesh bumpy = grid(5, 0.4);
  for (const auto v : bumpy.vertices()) {
    Vec3 p = bumpy.point(v);
    p[2] = 0.1 * std::sin(3.0 * p[0] + p[1]);
    bumpy.set_point(v, p);
  }
  const Mesh flat = grid(3, 2.0 / 3.0);
  const auto a = quality(flat, bumpy, 0.4).to_json();
  const auto b = quality(flat, bumpy, 0.4).to_json();
  EXPECT_EQ(a.dump(), b.dump());
  for (const char* key : {"target_edge", "original", "result", "distance", "normals", "topology"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_TRUE(a["result"]["angles"].contains("percent_min_below_30"));
  EXPECT_TRUE(a["result"]["triangle_quality"].contains("mean"));
  EXPECT_TRUE(a["result"]["valence"].contains("mean_interior_deviation"));
  EXPECT_TRUE(a["result"]["edge_length"].contains("percent_in_target_band"));
  EXPECT_TRUE(a["distance"]["result_to_original"].contains("rms_relative"));
  EXPECT_TRUE(a["topology"].contains("match"));
  // Default options: at least 100k area samples per side.
  EXPECT_GE(a["distance"]["result_to_original"]["area_samples"].get<std::size_t>(), 100000u);
}

}  // namespace
}  // namespace dynremesh
