// Semi-regular remeshing (core/semi_regular.h, thesis 4.3): every level's connectivity is exactly
// the uniform refinement of the previous level (rebuilt here from the previous level's faces and
// the parents of the new vertices, compared face by face), every vertex lies on D, the topology
// is D's, the skeleton is kept (corners stay, each bone edge becomes a chain of bone edges), and
// the command's argument errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "core/aabb_tree.h"
#include "core/domain.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/semi_regular.h"
#include "core/simplify.h"
#include "core/uniform_refinement.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

using Tri = std::array<int, 3>;
using Pair = std::pair<int, int>;

// A face up to rotation (orientation kept).
Tri canonical(Tri t) {
  std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
  return t;
}

std::vector<Tri> faces_of(const Mesh& m) {
  std::vector<Tri> out;
  for (auto f : m.faces()) {
    Tri t{};
    int k = 0;
    for (auto v : m.fv_range(f)) t[k++] = v.idx();
    out.push_back(canonical(t));
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The new vertex at the first third (trisected edges) or the middle (dyadic) of a -> b, from the
// parents the level reports; fails the test if the level lacks one.
class EdgePoints {
 public:
  EdgePoints(const SemiRegularLevel& l, int first_new) {
    for (std::size_t i = 0; i < l.parents.size(); ++i) {
      const auto& p = l.parents[i];
      const int v = first_new + int(i);
      if (p[2] < 0)
        edge_[{p[0], p[1]}] = v;
      else
        centre_[sorted(p)] = v;
    }
  }
  int at(int a, int b) const {
    auto it = edge_.find({a, b});
    if (it == edge_.end()) it = edge_.find({b, a});  // dyadic: one point, either direction
    EXPECT_TRUE(it != edge_.end()) << "no point on edge " << a << "-" << b;
    return it == edge_.end() ? -1 : it->second;
  }
  int third(int a, int b) const {  // trisected: the point a third of the way from a
    auto it = edge_.find({a, b});
    EXPECT_TRUE(it != edge_.end()) << "no third on edge " << a << "-" << b;
    return it == edge_.end() ? -1 : it->second;
  }
  int centre(Tri t) const {
    auto it = centre_.find(sorted(t));
    EXPECT_TRUE(it != centre_.end()) << "no centre in face " << t[0] << " " << t[1] << " " << t[2];
    return it == centre_.end() ? -1 : it->second;
  }
  std::size_t num_edge_points() const { return edge_.size(); }
  std::size_t num_centres() const { return centre_.size(); }

 private:
  static Tri sorted(Tri t) {
    std::sort(t.begin(), t.end());
    return t;
  }
  std::map<Pair, int> edge_;
  std::map<Tri, int> centre_;
};

std::vector<Tri> dyadic_faces(const Mesh& prev, const EdgePoints& pts) {
  std::vector<Tri> out;
  for (const Tri& t : faces_of(prev)) {
    const int ab = pts.at(t[0], t[1]), bc = pts.at(t[1], t[2]), ca = pts.at(t[2], t[0]);
    for (Tri c : {Tri{t[0], ab, ca}, Tri{t[1], bc, ab}, Tri{t[2], ca, bc}, Tri{ab, bc, ca}})
      out.push_back(canonical(c));
  }
  return out;
}

// Kobbelt's sqrt3 step: the 1-to-3 split, then every interior old edge a -> b (in face f1 with
// centre g1, its twin in f2 with centre g2) flipped to g1-g2, giving (a, g2, g1) and (b, g1, g2).
std::vector<Tri> sqrt3_faces(const Mesh& prev, const EdgePoints& pts) {
  std::vector<Tri> out;
  for (auto h : prev.halfedges()) {
    if (prev.is_boundary(h)) continue;
    const auto f1 = prev.face_handle(h);
    const auto o = prev.opposite_halfedge_handle(h);
    const int a = prev.from_vertex_handle(h).idx(), b = prev.to_vertex_handle(h).idx();
    auto centre_of = [&](FaceHandle f) {
      Tri t{};
      int k = 0;
      for (auto v : prev.fv_range(f)) t[k++] = v.idx();
      return pts.centre(t);
    };
    const int g1 = centre_of(f1);
    if (prev.is_boundary(o)) {
      out.push_back(canonical({a, b, g1}));
      continue;
    }
    const int g2 = centre_of(prev.face_handle(o));
    out.push_back(canonical({a, g2, g1}));  // each halfedge adds the face at its start
  }
  return out;
}

// The 1-to-9 split: corner triangles and the hexagon of edge thirds around the centre.
std::vector<Tri> triadic_faces(const Mesh& prev, const EdgePoints& pts) {
  std::vector<Tri> out;
  for (const Tri& t : faces_of(prev)) {
    const int g = pts.centre(t);
    std::vector<int> ring;
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3], c = t[(k + 2) % 3];
      out.push_back(canonical({a, pts.third(a, b), pts.third(a, c)}));
      ring.push_back(pts.third(a, b));
      ring.push_back(pts.third(b, a));
    }
    for (int k = 0; k < 6; ++k) out.push_back(canonical({g, ring[k], ring[(k + 1) % 6]}));
  }
  return out;
}

void expect_refines(const SemiRegularLevel& prev, const SemiRegularLevel& next,
                    const std::string& scheme) {
  const int first_new = int(prev.mesh.n_vertices());
  ASSERT_EQ(next.parents.size(), next.mesh.n_vertices() - prev.mesh.n_vertices());
  EXPECT_EQ(next.refused, 0u);
  const EdgePoints pts(next, first_new);
  const std::size_t f = prev.mesh.n_faces(), e = prev.mesh.n_edges();
  std::vector<Tri> expected;
  if (scheme == "midpoint") {
    EXPECT_EQ(next.mesh.n_faces(), 4 * f);
    EXPECT_EQ(pts.num_edge_points(), e);
    expected = dyadic_faces(prev.mesh, pts);
  } else if (scheme == "sqrt3") {
    EXPECT_EQ(next.mesh.n_faces(), 3 * f);
    EXPECT_EQ(pts.num_centres(), f);
    expected = sqrt3_faces(prev.mesh, pts);
  } else {
    EXPECT_EQ(next.mesh.n_faces(), 9 * f);
    EXPECT_EQ(pts.num_edge_points(), 2 * e);
    EXPECT_EQ(pts.num_centres(), f);
    expected = triadic_faces(prev.mesh, pts);
  }
  std::sort(expected.begin(), expected.end());
  const std::vector<Tri> actual = faces_of(next.mesh);
  std::vector<Tri> missing;
  std::set_difference(expected.begin(), expected.end(), actual.begin(), actual.end(),
                      std::back_inserter(missing));
  EXPECT_EQ(missing.size(), 0u) << "step " << next.step << ": faces of the uniform refinement "
                                << "missing from the level";
  EXPECT_EQ(expected.size(), actual.size());
}

// Every vertex on D: the link invariant (lifted link point = position within 1e-9 of the
// diagonal) and the distance to D's triangles.
void expect_on_domain(const Mesh& d, const SemiRegularLevel& l) {
  const Domain domain(d);
  const AabbTree tree(d);
  const double tol = 1e-9 * domain.bbox_diagonal();
  ASSERT_EQ(l.link.size(), l.mesh.n_vertices());
  std::size_t off_link = 0, off_surface = 0, bad = 0;
  for (auto v : l.mesh.vertices()) {
    const LinkPoint& lp = l.link[v.idx()];
    if (!is_valid_link(domain, lp)) {
      ++bad;
      continue;
    }
    if ((lift(domain, lp) - l.mesh.point(v)).norm() > tol) ++off_link;
    if ((tree.closest_point(l.mesh.point(v)).point - l.mesh.point(v)).norm() > tol) ++off_surface;
  }
  EXPECT_EQ(bad, 0u) << "step " << l.step;
  EXPECT_EQ(off_link, 0u) << "step " << l.step;
  EXPECT_EQ(off_surface, 0u) << "step " << l.step;
}

void expect_topology(const Mesh& d, const SemiRegularLevel& l) {
  const TopologySummary a = topology_summary(d), b = topology_summary(l.mesh);
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic) << "step " << l.step;
  EXPECT_EQ(a.boundary_loops, b.boundary_loops) << "step " << l.step;
  EXPECT_EQ(a.components, b.components) << "step " << l.step;
  test::expect_manifold(l.mesh, "step " + std::to_string(l.step));
  EXPECT_EQ(element_quality(l.mesh, std::nullopt).degenerate_faces, 0u) << "step " << l.step;
}

std::set<Pair> undirected(const std::vector<Pair>& edges) {
  std::set<Pair> out;
  for (auto [a, b] : edges) out.insert({std::min(a, b), std::max(a, b)});
  return out;
}

// Corners stay (same vertices, same places) and every bone edge becomes the chain through its
// new points (two bones for the dyadic split, three for the triadic one).
void expect_skeleton_kept(const SemiRegularLevel& prev, const SemiRegularLevel& next,
                          bool triadic) {
  EXPECT_EQ(prev.corners, next.corners) << "step " << next.step;
  for (int c : prev.corners)
    EXPECT_EQ(prev.mesh.point(VertexHandle(c)), next.mesh.point(VertexHandle(c)));
  const EdgePoints pts(next, int(prev.mesh.n_vertices()));
  std::vector<Pair> chains;
  for (auto [a, b] : prev.bone_edges) {
    if (triadic) {
      const int p = pts.third(a, b), q = pts.third(b, a);
      chains.insert(chains.end(), {{a, p}, {p, q}, {q, b}});
    } else {
      const int m = pts.at(a, b);
      chains.insert(chains.end(), {{a, m}, {m, b}});
    }
  }
  EXPECT_EQ(undirected(chains), undirected(next.bone_edges)) << "step " << next.step;
}

SemiRegularResult run(const Mesh& d, std::size_t base, int levels, SubdivisionScheme scheme,
                      const SkeletonSpec& skeleton = {}) {
  SemiRegularOptions o;
  o.base_faces = base;
  o.levels = levels;
  o.scheme = scheme;
  o.skeleton = skeleton;
  return semi_regular(d, o);
}

void expect_hierarchy(const Mesh& d, const SemiRegularResult& r, const std::string& scheme,
                      bool skeleton) {
  for (std::size_t i = 0; i < r.levels.size(); ++i) {
    expect_on_domain(d, r.levels[i]);
    expect_topology(d, r.levels[i]);
    if (i == 0) continue;
    expect_refines(r.levels[i - 1], r.levels[i], scheme);
    if (skeleton) expect_skeleton_kept(r.levels[i - 1], r.levels[i], scheme == "triadic");
  }
}

}  // namespace

TEST(SemiRegular, MidpointOnASphereIsTheDyadicRefinement) {
  const Mesh d = test::sphere(4);
  const auto r = run(d, 120, 3, SubdivisionScheme::Midpoint);
  ASSERT_EQ(r.levels.size(), 4u);
  EXPECT_FALSE(r.two_steps_at_once);
  EXPECT_NEAR(double(r.levels[0].mesh.n_faces()), 120.0, 6.0);
  expect_hierarchy(d, r, "midpoint", false);
}

TEST(SemiRegular, Sqrt3OnASphereIsKobbeltsStep) {
  const Mesh d = test::sphere(4);
  const auto r = run(d, 120, 3, SubdivisionScheme::Sqrt3);
  ASSERT_EQ(r.levels.size(), 4u);
  EXPECT_FALSE(r.two_steps_at_once);
  expect_hierarchy(d, r, "sqrt3", false);
}

TEST(SemiRegular, Sqrt3WithASkeletonSplitsOneToNine) {
  const Mesh d = test::cube(8);
  const SkeletonSpec features = select_features(d, FeatureOptions{});
  ASSERT_GT(features.bone_edges.size(), 0u);
  const auto r = run(d, 150, 4, SubdivisionScheme::Sqrt3, features);
  ASSERT_EQ(r.levels.size(), 3u);  // steps 0, 2, 4
  EXPECT_TRUE(r.two_steps_at_once);
  EXPECT_EQ(r.levels[1].step, 2);
  EXPECT_EQ(r.levels[0].corners.size(), 8u);
  expect_hierarchy(d, r, "triadic", true);
}

TEST(SemiRegular, MidpointKeepsTheCubesSkeleton) {
  const Mesh d = test::cube(8);
  const auto r = run(d, 150, 2, SubdivisionScheme::Midpoint, select_features(d, FeatureOptions{}));
  EXPECT_EQ(r.levels[0].corners.size(), 8u);
  expect_hierarchy(d, r, "midpoint", true);
}

TEST(SemiRegular, MidpointKeepsFandisksSkeleton) {
  const Mesh d = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  const auto r = run(d, 1000, 2, SubdivisionScheme::Midpoint, select_features(d, FeatureOptions{}));
  ASSERT_EQ(r.levels.size(), 3u);
  EXPECT_GT(r.levels[0].bone_edges.size(), 0u);
  expect_hierarchy(d, r, "midpoint", true);
}

TEST(SemiRegular, BoundaryMeshUsesTheTriadicSplit) {
  // D's boundary is a bone, so sqrt3 on an open mesh takes two steps at once.
  const Mesh d = test::grid(12, 1.0, [](double x, double y) { return 0.2 * x * y; });
  const auto r = run(d, 60, 2, SubdivisionScheme::Sqrt3);
  EXPECT_TRUE(r.two_steps_at_once);
  expect_hierarchy(d, r, "triadic", true);
}

TEST(SemiRegular, BadOptionsThrow) {
  const Mesh d = test::cube(4);
  EXPECT_NE(test::error_of([&] { run(d, 2, 1, SubdivisionScheme::Midpoint); }), "");
  EXPECT_NE(test::error_of([&] { run(d, 50, -1, SubdivisionScheme::Midpoint); }), "");
  EXPECT_NE(test::error_of([&] { run(d, 1000000, 9, SubdivisionScheme::Midpoint); }), "");
  const std::string odd = test::error_of(
      [&] { run(d, 50, 1, SubdivisionScheme::Sqrt3, select_features(d, FeatureOptions{})); });
  EXPECT_NE(odd.find("even"), std::string::npos) << odd;
  EXPECT_NE(test::error_of([] { parse_subdivision_scheme("loop"); }), "");
}

TEST(SemiRegular, BadArgumentsExitTwo) {
  const std::string in = test::shared_mesh("fandisk.obj"), out = "/tmp/semireg_bad";
  const std::string cmd = "semiregular " + in + " " + out;
  EXPECT_EQ(test::run_cli(cmd + " --levels 2").first, 2);                 // no --base-faces
  EXPECT_EQ(test::run_cli(cmd + " --base-faces 100").first, 2);           // no --levels
  EXPECT_EQ(test::run_cli(cmd + " --base-faces 2 --levels 1").first, 2);  // too few faces
  EXPECT_EQ(test::run_cli(cmd + " --base-faces abc --levels 1").first, 2);
  EXPECT_EQ(test::run_cli(cmd + " --base-faces 100 --levels -1").first, 2);
  EXPECT_EQ(test::run_cli(cmd + " --base-faces 100 --levels 1 --scheme loop").first, 2);
  EXPECT_EQ(test::run_cli(cmd + " --base-faces 1000000 --levels 9").first, 2);
  auto [code, output] = test::run_cli(cmd + " --base-faces 100 --levels 1 --scheme sqrt3");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("even"), std::string::npos) << output;
  EXPECT_EQ(
      test::run_cli("semiregular /nonexistent.off " + out + " --base-faces 100 --levels 1").first,
      2);
}

TEST(SemiRegular, CommandWritesEveryLevel) {
  const std::string in = test::shared_mesh("fandisk.obj"), prefix = "/tmp/semireg_fandisk";
  for (int k = 0; k <= 2; ++k) std::filesystem::remove(prefix + "_L" + std::to_string(k) + ".obj");
  auto [code, output] = test::run_cli("semiregular " + in + " " + prefix +
                                      " --base-faces 400 --levels 2 --no-quality");
  ASSERT_EQ(code, 0) << output;
  const std::size_t base = load_mesh(prefix + "_L0.obj").mesh.n_faces();
  EXPECT_NEAR(double(base), 400.0, 20.0);
  EXPECT_EQ(load_mesh(prefix + "_L1.obj").mesh.n_faces(), 4 * base);
  EXPECT_EQ(load_mesh(prefix + "_L2.obj").mesh.n_faces(), 16 * base);
  EXPECT_NE(output.find("\"levels\""), std::string::npos);
}

TEST(SemiRegular, SameHierarchyOnAnyThreadCount) {
  // The placements and relaxation moves of a class are worked out concurrently and made in a
  // fixed order (relaxation_classes.h), so the thread count leaves no trace; fandisk has bones.
  const Mesh d = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  FeatureOptions fo = FeatureOptions::parse("auto", kDefaultFeatureAngle);
  fo.min_length = semi_regular_base_edge(d, 200);
  std::vector<SemiRegularResult> runs;
  for (int threads : {1, 2, 3}) {
    SemiRegularOptions o;
    o.base_faces = 200;
    o.levels = 2;
    o.skeleton = select_features(d, fo);
    o.threads = threads;
    runs.push_back(semi_regular(d, o));
  }
  for (std::size_t k = 1; k < runs.size(); ++k) {
    ASSERT_EQ(runs[k].levels.size(), runs[0].levels.size());
    for (std::size_t i = 0; i < runs[0].levels.size(); ++i) {
      const Mesh& a = runs[0].levels[i].mesh;
      const Mesh& b = runs[k].levels[i].mesh;
      ASSERT_EQ(a.n_vertices(), b.n_vertices()) << "level " << i;
      ASSERT_EQ(a.n_faces(), b.n_faces()) << "level " << i;
      for (auto v : a.vertices()) ASSERT_EQ(a.point(v), b.point(v)) << "level " << i;
      for (auto f : a.faces()) {
        std::vector<int> fa, fb;
        for (auto v : a.fv_range(f)) fa.push_back(v.idx());
        for (auto v : b.fv_range(f)) fb.push_back(v.idx());
        ASSERT_EQ(fa, fb) << "level " << i << ", face " << f.idx();
      }
    }
  }
}

TEST(SemiRegular, PlacementsBorrowTheSplitCornersKeptMaps) {
  // A new vertex is placed in a split corner's kept map when one holds its ring, and in a map
  // built for it only when none does; the kept maps change where it goes, never the connectivity.
  const Mesh d = test::sphere(4);
  RemeshParams params;
  params.targets = EdgeTargets::from_length(semi_regular_base_edge(d, 120));
  Remesher r(d, params);
  SimplifyOptions so;
  so.faces = 120;
  simplify(r, so);
  std::vector<LocalParamPtr> kept(r.mesh().n_vertices());  // by handle: M keeps deleted slots
  for (auto v : r.mesh().vertices()) kept[v.idx()] = ring_map(r, v);
  const std::size_t old_vertices = kept.size();
  const Refinement ref = refine_uniformly(r, RefinementKind::Dyadic, 1, kept);
  ASSERT_EQ(ref.maps.size(), ref.added.size());
  ASSERT_EQ(ref.borrowed.size(), ref.added.size());
  std::size_t borrowed = 0;
  for (std::size_t i = 0; i < ref.added.size(); ++i) {
    ASSERT_TRUE(ref.maps[i]) << "vertex " << ref.added[i].idx();
    const auto& p = ref.parents[i];
    const bool from_corner = std::any_of(p.begin(), p.end(), [&](int c) {
      return c >= 0 && std::size_t(c) < old_vertices && kept[c] == ref.maps[i];
    });
    EXPECT_EQ(from_corner, bool(ref.borrowed[i])) << "vertex " << ref.added[i].idx();
    borrowed += ref.borrowed[i];
  }
  // On a smooth sphere the corners' ring maps hold almost every new ring.
  EXPECT_GT(borrowed, ref.added.size() * 9 / 10);
  EXPECT_EQ(ref.refused, 0u);
}

TEST(SemiRegular, AnyMapReuseGivesTheUniformRefinement) {
  const Mesh d = test::sphere(4);
  for (int reuse : {0, 2}) {
    SemiRegularOptions o;
    o.base_faces = 120;
    o.levels = 3;
    o.map_reuse_levels = reuse;
    expect_hierarchy(d, semi_regular(d, o), "midpoint", false);
  }
}

TEST(SemiRegular, SameInputSameOutput) {
  // Deterministic: the per-thread buffers of the map builder and the profile LU, reused from one
  // map to the next, and the relaxation's settled-vertex skips leave no trace between runs.
  const Mesh d = test::sphere(4);
  const auto a = run(d, 120, 2, SubdivisionScheme::Midpoint);
  const auto b = run(d, 120, 2, SubdivisionScheme::Midpoint);
  ASSERT_EQ(a.levels.size(), b.levels.size());
  for (std::size_t i = 0; i < a.levels.size(); ++i) {
    ASSERT_EQ(a.levels[i].mesh.n_vertices(), b.levels[i].mesh.n_vertices());
    for (auto v : a.levels[i].mesh.vertices())
      EXPECT_EQ(a.levels[i].mesh.point(v), b.levels[i].mesh.point(v)) << "level " << i;
  }
}
