// Local parameterizations (thesis 3.1): Floater's map reproduces planar patches, the minimal
// local domain covers what it must, point location inverts the map.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/coverage.h"
#include "core/domain.h"
#include "core/io.h"
#include "core/local_param.h"
#include "core/param_cache.h"
#include "core/shape_preserving.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

// A jittered planar grid as a raw patch (positions + faces) with the boundary flagged.
struct Patch {
  std::vector<Vec3> positions;
  std::vector<std::array<int, 3>> faces;
  std::vector<char> boundary;
};

Patch jittered_planar_patch(int n, unsigned seed) {
  Mesh m = test::flat_grid(n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3 / n, 0.3 / n);
  Patch p;
  for (auto v : m.vertices()) {
    Vec3 x = m.point(v);
    if (!m.is_boundary(v)) x += Vec3(jitter(rng), jitter(rng), 0);
    p.positions.push_back(x);
    p.boundary.push_back(m.is_boundary(v));
  }
  for (auto f : m.faces()) {
    std::array<int, 3> c;
    int k = 0;
    for (auto v : f.vertices()) c[k++] = v.idx();
    p.faces.push_back(c);
  }
  return p;
}

}  // namespace

TEST(ShapePreserving, ReproducesPlanarPatches) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    Patch p = jittered_planar_patch(6, seed);
    std::vector<Vec2> uv(p.positions.size(), Vec2(0, 0));
    for (std::size_t i = 0; i < uv.size(); ++i)
      if (p.boundary[i]) uv[i] = Vec2(p.positions[i][0], p.positions[i][1]);
    ASSERT_TRUE(shape_preserving_parameterization(p.positions, p.faces, p.boundary, uv));
    for (std::size_t i = 0; i < uv.size(); ++i) {
      EXPECT_NEAR(uv[i].x(), p.positions[i][0], 1e-9) << "vertex " << i;
      EXPECT_NEAR(uv[i].y(), p.positions[i][1], 1e-9) << "vertex " << i;
    }
  }
}

TEST(ShapePreserving, CachedWeightsGiveTheFreshMapBitForBit) {
  // A curved patch (Floater's map differs from the projection), its boundary on a square.
  Patch p = jittered_planar_patch(7, 5);
  for (auto& x : p.positions) x[2] = 0.3 * std::sin(3 * x[0]) * std::cos(2 * x[1]);
  std::vector<Vec2> start(p.positions.size(), Vec2(0, 0));
  for (std::size_t i = 0; i < start.size(); ++i)
    if (p.boundary[i]) start[i] = Vec2(p.positions[i][0], p.positions[i][1]);
  std::vector<int> ids(p.positions.size());
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(3 * i + 1);
  auto solve = [&](FloaterWeightCache* cache) {
    std::vector<Vec2> uv = start;
    const bool ok =
        cache ? shape_preserving_parameterization(p.positions, p.faces, p.boundary, uv, ids, *cache)
              : shape_preserving_parameterization(p.positions, p.faces, p.boundary, uv);
    EXPECT_TRUE(ok);
    return uv;
  };
  FloaterWeightCache cache;
  cache.bind(1);
  const auto fresh = solve(nullptr);
  EXPECT_EQ(solve(&cache), fresh);  // filled
  EXPECT_EQ(solve(&cache), fresh);  // answered from the cache
  // A moved vertex with a new revision: the cache forgets, and the map follows the new shape.
  p.positions[24][2] += 0.2;
  cache.bind(2);
  const auto moved = solve(nullptr);
  EXPECT_NE(moved, fresh);
  EXPECT_EQ(solve(&cache), moved);
}

TEST(ShapePreserving, WeightsAreConvexAndReproduceTheCenter) {
  // A planar star: the weights must reproduce the center exactly (linear precision).
  const Vec3 center(0.1, -0.2, 0);
  std::vector<Vec3> ring;
  for (int k = 0; k < 7; ++k) {
    const double phi = 2 * M_PI * k / 7 + 0.1 * std::sin(k);
    const double r = 1.0 + 0.3 * std::cos(3 * k);
    ring.emplace_back(r * std::cos(phi), r * std::sin(phi), 0);
  }
  const auto w = shape_preserving_weights(center, ring);
  Vec3 sum(0, 0, 0);
  double total = 0;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    EXPECT_GE(w[k], 0);
    sum += ring[k] * w[k];
    total += w[k];
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_NEAR((sum - center).norm(), 0.0, 1e-12);
}

TEST(LocalParam, MinimalDomainContainsRequiredFacesAndInvertsMap) {
  Domain d(test::grid(10, 1.0, [](double x, double y) { return 0.3 * std::sin(3 * x + 2 * y); }));
  const int start = 95;
  const std::vector<int> required = {94, 96, 75, 115};
  const Vec3 center = d.centroid(start);
  const int s[1] = {start};
  auto built = build_local_param(d, center, s, required, {}, LocalParamOptions{});
  ASSERT_TRUE(built.param);
  for (int f : required) EXPECT_TRUE(built.param->contains_face(f)) << f;
  // Round trip: a link point maps into the plane and locates back to the same point of D.
  LinkPoint lp{start, Vec3(0.2, 0.5, 0.3)};
  auto uv = built.param->map(d, lp);
  ASSERT_TRUE(uv);
  auto back = built.param->locate(d, *uv);
  ASSERT_TRUE(back);
  EXPECT_NEAR((lift(d, *back) - lift(d, lp)).norm(), 0.0, 1e-12);
  // Every triangle of the map keeps its orientation (no fold-over).
  for (int i = 0; i < built.param->num_faces(); ++i) {
    Vec2 t[3];
    built.param->triangle(i, t);
    EXPECT_GT(orient2d(t[0], t[1], t[2]), 0);
  }
}

TEST(LocalParam, CurvedDomainUsesShapePreservingMapOrCircle) {
  // A tightly curved region (half of a small sphere) has a wide normal cone: no projection.
  Domain d(test::sphere(3));
  const Vec3 center = d.centroid(0);
  std::vector<int> required;
  for (int f = 0; f < d.num_faces(); ++f)
    if ((d.centroid(f) - center).norm() < 0.9) required.push_back(f);
  const int s[1] = {0};
  LocalParamOptions opt;
  auto floater = build_local_param(d, center, s, required, {}, opt);
  ASSERT_TRUE(floater.param);
  EXPECT_EQ(floater.param->kind(), LocalParam::Kind::ShapePreserving);
  opt.circle_boundary = true;
  auto circle = build_local_param(d, center, s, required, {}, opt);
  ASSERT_TRUE(circle.param);
  EXPECT_EQ(circle.param->kind(), LocalParam::Kind::Circle);
}

// A map whose projected boundary folds is retried with the circle boundary in the same call,
// in the same factored system: it must be exactly the map a circle build of the same faces
// gives, and without circle_on_first_fold the fold is reported instead.
TEST(LocalParam, FoldedMapIsRetriedOnTheCircleInTheSameSystem) {
  const Domain d(load_mesh(test::shared_mesh("kitten.off")).mesh);
  const double radius = 12 * d.mean_edge_length();  // wide, curved disks: some fold
  int retried = 0, plain = 0;
  for (int start = 0; start < d.num_faces() && retried < 5; start += 97) {
    const Vec3 center = d.centroid(start);
    std::vector<int> required;
    for (int f = 0; f < d.num_faces(); ++f)
      if ((d.centroid(f) - center).norm() < radius) required.push_back(f);
    const int s[1] = {start};
    LocalParamOptions opt;
    const auto built = build_local_param(d, center, s, required, {}, opt);
    if (!built.circle_after_fold) {
      ++plain;
      if (built.param) {
        EXPECT_NE(built.param->kind(), LocalParam::Kind::Circle);
      }
      continue;
    }
    ++retried;
    ASSERT_TRUE(built.param) << start;
    EXPECT_EQ(built.param->kind(), LocalParam::Kind::Circle);
    opt.circle_boundary = true;
    const auto circle = build_local_param(d, center, s, required, {}, opt);
    ASSERT_TRUE(circle.param);
    EXPECT_FALSE(circle.circle_after_fold);
    ASSERT_EQ(circle.param->faces(), built.param->faces());
    for (int i = 0; i < built.param->num_faces(); ++i) {
      Vec2 a[3], b[3];
      built.param->triangle(i, a);
      circle.param->triangle(i, b);
      for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(a[k].x(), b[k].x());
        EXPECT_EQ(a[k].y(), b[k].y());
      }
    }
    opt.circle_boundary = false;
    opt.circle_on_first_fold = false;
    const auto refused = build_local_param(d, center, s, required, {}, opt);
    EXPECT_FALSE(refused.param);
    EXPECT_EQ(refused.status, LocalParamStatus::Folded);
    EXPECT_FALSE(refused.circle_after_fold);
  }
  std::printf("%d maps retried on the circle, %d not\n", retried, plain);
  EXPECT_GT(retried, 0) << "no map folded: the test domain is too flat";
  EXPECT_GT(plain, 0);
}

TEST(LocalParam, ClosedSurfaceIsNeverADisk) {
  Domain d(test::sphere(1));
  std::vector<int> all;
  for (int f = 0; f < d.num_faces(); ++f) all.push_back(f);
  const int s[1] = {0};
  auto built = build_local_param(d, d.centroid(0), s, all, {}, LocalParamOptions{});
  EXPECT_FALSE(built.param);
  EXPECT_EQ(built.status, LocalParamStatus::NotDisk);
}

// A request that failed is not built again while its inputs stay the same (building depends on
// nothing else), and a different request is built.
TEST(LocalParamCache, RepeatedFailingRequestIsAnsweredFromTheRecord) {
  Mesh m = test::sphere(1);
  const Domain d(m);
  LocalParamCache cache(m, d, LocalParamOptions{});
  std::vector<int> all;
  for (int f = 0; f < d.num_faces(); ++f) all.push_back(f);
  const int s[1] = {0};
  const VertexHandle v(0);
  EXPECT_EQ(cache.get(v, d.centroid(0), s, all, {}), nullptr);  // the whole sphere: no disk
  EXPECT_EQ(cache.stats().repeated_failures, 0u);
  EXPECT_EQ(cache.get(v, d.centroid(0), s, all, {}), nullptr);
  EXPECT_EQ(cache.stats().repeated_failures, 1u);
  EXPECT_EQ(cache.stats().failures, 2u);
  const int one[1] = {0};
  EXPECT_NE(cache.get(v, d.centroid(0), s, one, {}), nullptr);  // a small request still builds
  EXPECT_EQ(cache.stats().repeated_failures, 1u);
}

namespace {
// The coverage tests' domain: an n x n grid with a gentle wave, so that the maps are curved.
Domain wavy_grid(int n) {
  return Domain(test::grid(n, 1.0, [](double x, double y) { return 0.05 * std::sin(2 * x + y); }));
}

// A map of d grown from face `start` until it holds every stride-th face of [from, to).
LocalParamPtr map_holding(const Domain& d, int start, int from, int to, int stride) {
  const int s[1] = {start};
  std::vector<int> required;
  for (int f = from; f < to; f += stride) required.push_back(f);
  return build_local_param(d, d.centroid(start), s, required, {}, LocalParamOptions{}).param;
}
}  // namespace

TEST(Coverage, RingSearchGivesTheSameCoverageAsOneSearchPerTriangle) {
  // The relaxation searches a map once for a whole 1-ring and measures each triangle against
  // that list (any superset of the faces near the triangle); the result must equal a search per
  // triangle, bit for bit.
  const Domain d = wavy_grid(12);
  const LocalParamPtr built = map_holding(d, 140, 100, 180, 7);
  ASSERT_TRUE(built);
  const LocalParam& param = *built;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> bary(0.05, 1.0);
  std::vector<int> faces(param.num_faces());
  for (int i = 0; i < param.num_faces(); ++i) faces[i] = i;
  CoverageCandidates all;
  all.assign(param, faces);
  for (int trial = 0; trial < 50; ++trial) {
    Vec2 tri[3];
    for (auto& corner : tri) {  // a point inside a random local face
      Vec2 t[3];
      param.triangle(static_cast<int>(rng() % param.num_faces()), t);
      const double a = bary(rng), b = bary(rng), c = bary(rng);
      corner = (t[0] * a + t[1] * b + t[2] * c) / (a + b + c);
    }
    if (orient2d(tri[0], tri[1], tri[2]) < 0) std::swap(tri[1], tri[2]);
    Coverage one, ring;
    const double f1 = measure_coverage(d, param, tri, one);
    const double f2 = measure_coverage(d, param, tri, all, ring);
    EXPECT_EQ(f1, f2);
    EXPECT_EQ(std::vector<int>(one.faces.begin(), one.faces.end()),
              std::vector<int>(ring.faces.begin(), ring.faces.end()));
    EXPECT_EQ(one.area, ring.area);
    EXPECT_TRUE(std::is_sorted(one.faces.begin(), one.faces.end()));
  }
}

TEST(Coverage, CandidatesOfABoxAreTheMapsFacesNearItWithTheirCorners) {
  // find() scans a small map itself (keeping the corners it reads) and asks a large one's grid:
  // either way exactly faces_near's faces, ascending, with each face's corners and box.
  const Domain small = wavy_grid(8), large = wavy_grid(30);  // 128 and 1800 faces
  std::vector<bool> grids;
  for (const LocalParamPtr& built : {map_holding(small, 60, 40, 80, 3),         // a scan
                                     map_holding(large, 900, 500, 1300, 5)}) {  // a grid
    ASSERT_TRUE(built);
    grids.push_back(built->has_grid());
    const LocalParam& param = *built;
    Vec2 t0[3];
    param.triangle(0, t0);
    const double edge = (t0[1] - t0[0]).norm();
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> face(0, param.num_faces() - 1);
    for (int trial = 0; trial < 20; ++trial) {
      Vec2 t[3];
      param.triangle(face(rng), t);
      const double grow = 0.5 * edge * (trial % 4);
      const std::array<double, 4> box = {t[0].x() - grow, t[0].y() - grow, t[0].x() + grow,
                                         t[0].y() + grow};
      std::vector<int> near;
      param.faces_near(box, near);
      CoverageCandidates found;
      found.find(param, box);
      ASSERT_EQ(found.faces, near);
      ASSERT_EQ(found.corners.size(), near.size());
      ASSERT_EQ(found.boxes.size(), near.size());
      for (std::size_t k = 0; k < near.size(); ++k) {
        Vec2 c[3];
        param.triangle(near[k], c);
        for (int j = 0; j < 3; ++j) EXPECT_EQ(found.corners[k][j], c[j]);
        EXPECT_EQ(found.boxes[k], param.box(near[k]));
      }
    }
  }
  EXPECT_EQ(grids, (std::vector<bool>{false, true}));  // both paths were tested
}

TEST(LocalParam, LocalNumbersFindEveryFaceAndVertexOfTheMapAndNoOther) {
  const Domain d = wavy_grid(30);
  const LocalParamPtr built = map_holding(d, 900, 500, 1300, 5);
  ASSERT_TRUE(built);
  const LocalParam& param = *built;
  std::vector<char> in_map(d.num_faces(), 0);
  for (int i = 0; i < param.num_faces(); ++i) {
    EXPECT_EQ(param.local_face(param.domain_face(i)), i);
    in_map[param.domain_face(i)] = 1;
  }
  for (int f = 0; f < d.num_faces(); ++f) {
    if (!in_map[f]) {
      EXPECT_EQ(param.local_face(f), -1) << "face " << f;
    }
  }
  // Local vertex numbers: 0, 1, ... in ascending D order over the map's corners, -1 elsewhere.
  std::vector<char> corner(d.mesh().n_vertices(), 0);
  for (int i = 0; i < param.num_faces(); ++i)
    for (int v : d.corners(param.domain_face(i))) corner[v] = 1;
  int next = 0;
  for (int v = 0; v < static_cast<int>(corner.size()); ++v)
    EXPECT_EQ(param.local_vertex(v), corner[v] ? next++ : -1) << "vertex " << v;
}

TEST(LocalParam, FacesNearAreEveryOverlappingBoxOnceAscending) {
  // A map of a few hundred faces answers box queries from a uniform grid, where a face spans
  // several cells: each face whose box overlaps the query must come back once, in ascending
  // order (C(Delta) sets are built in that order), as a scan of every face gives them.
  const Domain d = wavy_grid(30);
  const LocalParamPtr built = map_holding(d, 900, 500, 1300, 5);
  ASSERT_TRUE(built);
  const LocalParam& param = *built;
  ASSERT_GE(param.num_faces(), 256);  // the grid's size (local_param.cpp, kGridFaces)
  std::array<double, 4> all = param.box(0);
  for (int i = 0; i < param.num_faces(); ++i) {
    const auto& b = param.box(i);
    all = {std::min(all[0], b[0]), std::min(all[1], b[1]), std::max(all[2], b[2]),
           std::max(all[3], b[3])};
  }
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> x(all[0] - 0.1, all[2] + 0.1), y(all[1] - 0.1, all[3]);
  std::uniform_real_distribution<double> size(0.0, 0.3 * (all[2] - all[0]));
  std::vector<int> near;
  for (int trial = 0; trial < 300; ++trial) {
    const double x0 = x(rng), y0 = y(rng);
    const std::array<double, 4> box = {x0, y0, x0 + size(rng), y0 + size(rng)};
    param.faces_near(box, near);
    std::vector<int> expected;
    for (int i = 0; i < param.num_faces(); ++i) {
      const auto& b = param.box(i);
      if (!(b[2] < box[0] || box[2] < b[0] || b[3] < box[1] || box[3] < b[1]))
        expected.push_back(i);
    }
    EXPECT_EQ(near, expected) << "query " << trial;
  }
}

namespace {
using Triangle2 = std::array<Vec2, 3>;

// A fan of `n` triangles around `center` with corners at radius r (jittered), counter-clockwise.
std::vector<Triangle2> random_fan(std::mt19937& rng, const Vec2& center, int n, double r) {
  std::uniform_real_distribution<double> jitter(0.7, 1.3);
  std::vector<Vec2> corners;
  for (int k = 0; k < n; ++k) {
    const double phi = (k + 0.4 * (jitter(rng) - 1.0)) * 2 * M_PI / n;
    corners.push_back(center + Vec2(std::cos(phi), std::sin(phi)) * (r * jitter(rng)));
  }
  std::vector<Triangle2> fan;
  for (int k = 0; k < n; ++k) fan.push_back({center, corners[k], corners[(k + 1) % n]});
  return fan;
}
}  // namespace

TEST(Coverage, MeasurementAgreesWithClippingEveryFace) {
  // The measurement skips faces by their boxes and counts whole faces without clipping; the
  // result must be what clipping every face of the map against the triangle gives: the same
  // faces (but for slivers of rounding size) and the same shares. Triangles as the relaxation
  // measures them: the fans of moved 1-rings.
  const Domain d = wavy_grid(12);
  const LocalParamPtr built = map_holding(d, 140, 60, 230, 3);
  ASSERT_TRUE(built);
  const LocalParam& param = *built;
  std::vector<int> faces(param.num_faces());
  for (int i = 0; i < param.num_faces(); ++i) faces[i] = i;
  CoverageCandidates all;
  all.assign(param, faces);
  std::mt19937 rng(11);
  Vec2 t0[3];
  param.triangle(param.local_face(140), t0);
  const Vec2 center = (t0[0] + t0[1] + t0[2]) / 3.0;
  const double edge = (t0[1] - t0[0]).norm();
  std::size_t clipped_faces = 0;
  // Triangles smaller than D's, about as large and larger.
  for (auto [n, r] : {std::pair{6, 0.4}, {7, 1.0}, {5, 2.5}, {25, 1.5}}) {
    for (int trial = 0; trial < 10; ++trial) {
      const auto fan = random_fan(rng, center, n, r * edge);
      for (std::size_t k = 0; k < fan.size(); ++k) {
        const Vec2 tri[3] = {fan[k][0], fan[k][1], fan[k][2]};
        const double tri_area = 0.5 * orient2d(tri[0], tri[1], tri[2]);
        Coverage c;
        measure_coverage(d, param, tri, all, c);
        double area = 0;
        for (int i = 0; i < param.num_faces(); ++i) {
          Vec2 t[3];
          param.triangle(i, t);
          const double a = clipped_area(t, tri);
          const auto it = std::find(c.faces.begin(), c.faces.end(), param.domain_face(i));
          const double share = it == c.faces.end() ? 0.0 : c.shares[it - c.faces.begin()];
          const double expected = a / (0.5 * orient2d(t[0], t[1], t[2]));
          EXPECT_NEAR(share, expected, 1e-9) << "fan triangle " << k << ", local face " << i;
          area += d.area(param.domain_face(i)) * expected;
          if (a > 1e-12 * tri_area) {
            EXPECT_NE(it, c.faces.end());
            clipped_faces += a < 0.999 * tri_area && expected < 0.999;  // a partial overlap
          }
        }
        EXPECT_NEAR(c.area, area, 1e-9 * area);
      }
    }
  }
  EXPECT_GT(clipped_faces, 100u);  // the clipping path was exercised, not only whole faces
}

TEST(Coverage, RingAreaIsTheSumOfTheRingsSetsAfterSetsAndRescales) {
  // The store keeps each face's A twice, in its set and densely for ring_area (the relaxation's
  // weights): both must agree after a set is replaced and after D moves (rescale).
  Mesh grid = test::grid(6, 1.0, [](double x, double y) { return 0.1 * x * y; });
  Mesh m = grid;
  Domain d(grid);
  CoverageStore store(m);
  for (auto f : m.faces())
    store.set(f, Coverage{{f.idx(), (f.idx() + 1) % int(m.n_faces())}, 0.0, {0.25, 0.5}});
  auto sum_of_sets = [&](VertexHandle v) {
    double sum = 0;
    for (auto f : m.vf_range(v)) sum += store.coverage(f).area;
    return sum;
  };
  for (auto v : m.vertices()) EXPECT_EQ(store.ring_area(v), 0.0);
  for (auto f : m.faces()) ASSERT_TRUE(store.rescale(f, d));
  for (auto v : m.vertices()) {
    EXPECT_GT(store.ring_area(v), 0.0);
    EXPECT_EQ(store.ring_area(v), sum_of_sets(v)) << "vertex " << v.idx();
  }
  const FaceHandle f0(0);
  store.set(f0, Coverage{{0}, 7.5, {1.0}});
  for (auto v : m.fv_range(f0)) EXPECT_EQ(store.ring_area(v), sum_of_sets(v));
}
