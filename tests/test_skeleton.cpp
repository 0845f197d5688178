// The skeleton (thesis 3.3.3): feature detection, the sidecar file, the restricted operators, and
// the invariants after remeshing: corners of D kept exactly, the skeleton's topology unchanged,
// bone edges of M on bone edges of D.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/curvature_field.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/ridge_closing.h"
#include "core/skeleton_file.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

RemeshParams feature_params(const Mesh& d, double factor) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(factor * Domain(d).mean_edge_length());
  p.skeleton = detect_features(d, kDefaultFeatureAngle);
  return p;
}

// The skeleton's topology: for every corner, the corners its bone chains lead to (a multiset of
// corner pairs, corners named by their D vertex), plus the number of closed loops without corners.
struct SkeletonTopology {
  std::multiset<std::pair<int, int>> chains;
  std::size_t loops = 0;
  bool operator==(const SkeletonTopology&) const = default;
};

SkeletonTopology topology_of_domain(const DomainSkeleton& s, const Mesh& d) {
  SkeletonTopology t;
  std::vector<char> seen(d.n_edges(), 0);
  for (auto v : d.vertices()) {
    if (!s.is_corner(v.idx())) continue;
    for (auto h : s.bone_halfedges(v.idx())) {
      HalfedgeHandle at = h;
      seen[d.edge_handle(at).idx()] = 1;
      while (!s.is_corner(d.to_vertex_handle(at).idx())) {
        const auto& out = s.bone_halfedges(d.to_vertex_handle(at).idx());
        at = out[0] == d.opposite_halfedge_handle(at) ? out[1] : out[0];
        seen[d.edge_handle(at).idx()] = 1;
      }
      t.chains.emplace(v.idx(), d.to_vertex_handle(at).idx());
    }
  }
  // Loops: bone edges no chain reached, counted by their connected pieces.
  for (auto e : d.edges()) {
    if (!s.is_bone(e) || seen[e.idx()]) continue;
    ++t.loops;
    HalfedgeHandle at = d.halfedge_handle(e, 0);
    while (!seen[d.edge_handle(at).idx()]) {
      seen[d.edge_handle(at).idx()] = 1;
      const auto& out = s.bone_halfedges(d.to_vertex_handle(at).idx());
      at = out[0] == d.opposite_halfedge_handle(at) ? out[1] : out[0];
    }
  }
  return t;
}

SkeletonTopology topology_of_remesh(const Remesher& r) {
  const Mesh& m = r.mesh();
  const Skeleton& s = r.skeleton();
  auto d_vertex = [&](VertexHandle v) { return domain_vertex_of(r.domain(), r.link(v)); };
  auto next_bone = [&](HalfedgeHandle at) -> HalfedgeHandle {
    for (auto h : m.voh_range(m.to_vertex_handle(at)))
      if (s.is_bone(m.edge_handle(h)) && h != m.opposite_halfedge_handle(at)) return h;
    return HalfedgeHandle();
  };
  SkeletonTopology t;
  std::vector<char> seen(m.n_edges(), 0);
  for (auto v : m.vertices()) {
    if (s.role(v) != SkeletonRole::Corner) continue;
    for (auto h : m.voh_range(v)) {
      if (!s.is_bone(m.edge_handle(h))) continue;
      HalfedgeHandle at = h;
      seen[m.edge_handle(at).idx()] = 1;
      while (s.role(m.to_vertex_handle(at)) == SkeletonRole::Bone) {
        at = next_bone(at);
        seen[m.edge_handle(at).idx()] = 1;
      }
      t.chains.emplace(d_vertex(v), d_vertex(m.to_vertex_handle(at)));
    }
  }
  for (auto e : m.edges()) {
    if (!s.is_bone(e) || seen[e.idx()]) continue;
    ++t.loops;
    HalfedgeHandle at = m.halfedge_handle(e, 0);
    while (!seen[m.edge_handle(at).idx()]) {
      seen[m.edge_handle(at).idx()] = 1;
      at = next_bone(at);
    }
  }
  return t;
}

struct CornerCheck {
  std::size_t corners = 0;
  std::vector<int> missing;  // D corners with no corner vertex of M
  std::size_t moved = 0;     // corner vertices of M not exactly at their D corner
};

CornerCheck check_corners(const Remesher& r) {
  std::map<int, VertexHandle> at_corner;
  for (auto v : r.mesh().vertices())
    if (r.skeleton().role(v) == SkeletonRole::Corner)
      at_corner[domain_vertex_of(r.domain(), r.link(v))] = v;
  CornerCheck c;
  for (auto v : r.domain().mesh().vertices()) {
    if (!r.domain_skeleton().is_corner(v.idx())) continue;
    ++c.corners;
    auto it = at_corner.find(v.idx());
    if (it == at_corner.end())
      c.missing.push_back(v.idx());
    else if (r.mesh().point(it->second) != r.domain().point(v.idx()))
      ++c.moved;
  }
  return c;
}

// Every corner of D has a vertex of M exactly on it.
void expect_corners_kept(const Remesher& r, const std::string& where) {
  const CornerCheck c = check_corners(r);
  for (int v : c.missing) {
    const Vec3& at = r.domain().point(v);
    ADD_FAILURE() << where << ": D corner " << v << " at (" << at[0] << ", " << at[1] << ", "
                  << at[2] << ") has no corner vertex of M";
  }
  EXPECT_EQ(c.moved, 0u) << where << ": corner vertices not exactly at D's corner";
}

// Bone edges of M lie on bone edges of D: both ends exactly on D's skeleton, and (with
// check_midpoints, at resolutions where chords of curved creases are short) the midpoint near it.
void expect_bones_on_domain_bones(const Remesher& r, const std::string& where,
                                  bool check_midpoints) {
  const Mesh& m = r.mesh();
  const double tol = 1e-9 * r.domain().bbox_diagonal();
  std::size_t off = 0;
  for (auto e : m.edges()) {
    if (!r.skeleton().is_bone(e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    for (auto v : {m.from_vertex_handle(h), m.to_vertex_handle(h)})
      if (!bone_point_of(r.domain(), r.domain_skeleton(), r.link(v))) ++off;
    if (!check_midpoints) continue;
    // The midpoint of a straight piece of M is on D's bone line when the line is straight there;
    // on a curved crease it is within the sagitta, so check the vertices exactly and the
    // midpoint against the bone segments near it.
    const Vec3 mid = (m.point(m.from_vertex_handle(h)) + m.point(m.to_vertex_handle(h))) * 0.5;
    double nearest = 1e300;
    const Mesh& d = r.domain().mesh();
    for (auto de : d.edges()) {
      if (!r.domain_skeleton().is_bone(de)) continue;
      const auto dh = d.halfedge_handle(de, 0);
      const Vec3 a = d.point(d.from_vertex_handle(dh)), b = d.point(d.to_vertex_handle(dh));
      const double t = std::clamp(OpenMesh::dot(mid - a, b - a) / (b - a).sqrnorm(), 0.0, 1.0);
      nearest = std::min(nearest, (a + (b - a) * t - mid).norm());
    }
    if (nearest > 0.05 * r.params().targets.target() + tol) ++off;
  }
  EXPECT_EQ(off, 0u) << where << ": bone edges of M off D's bones (of "
                     << r.skeleton().num_bone_edges() << ")";
}

// At coarse resolutions (factor > 1) the chords of curved creases leave the crease by their
// sagitta, so midpoints and feature fidelity are checked at factor <= 1 only.
void remesh_and_check(const Mesh& d, double factor, int iterations, const std::string& name) {
  const bool fine = factor <= 1.0;
  Remesher r(d, feature_params(d, factor));
  const SkeletonTopology before = topology_of_domain(r.domain_skeleton(), r.domain().mesh());
  ASSERT_GT(r.skeleton().num_bone_edges(), 0u);
  EXPECT_EQ(topology_of_remesh(r), before) << name << ": at the start";
  for (int i = 1; i <= iterations; ++i) {
    r.step();
    const std::string where = name + " x" + std::to_string(factor) + " step " + std::to_string(i);
    test::expect_link_valid(r, where);
    test::expect_manifold(r.mesh(), where);
    expect_corners_kept(r, where);
    EXPECT_EQ(topology_of_remesh(r), before) << where << ": skeleton topology changed";
  }
  expect_bones_on_domain_bones(r, name + " x" + std::to_string(factor), fine);
  const Mesh result = r.result();
  QualityOptions qo;
  qo.feature_angle = kDefaultFeatureAngle;
  const QualityReport q = quality(d, result, r.params().targets.target(), qo);
  EXPECT_TRUE(q.topology_matches) << name;
  EXPECT_EQ(q.fold_overs, 0u) << name;
  ASSERT_TRUE(q.feature_fidelity);
  if (fine) {
    EXPECT_LE(q.feature_fidelity->percent_missed, 0.1) << name << " x" << factor;
  }
}

}  // namespace

TEST(FeatureDetection, CubeEdgesAndCorners) {
  const Mesh cube = test::cube(4);
  const SkeletonSpec spec = detect_features(cube, kDefaultFeatureAngle);
  EXPECT_EQ(spec.bone_edges.size(), 12u * 4u);  // 12 cube edges of 4 segments each
  const Domain d(cube);
  const DomainSkeleton s(d, spec);
  int corners = 0;
  for (auto v : cube.vertices()) corners += s.is_corner(v.idx());
  EXPECT_EQ(corners, 8);
}

TEST(FeatureDetection, NoiseSpursArePrunedAndSliversUndoubled) {
  // A flat grid with one lifted vertex: its edges fold sharply, but form a short star (spurs).
  Mesh g = test::flat_grid(8);
  g.set_point(VertexHandle(40), g.point(VertexHandle(40)) + Vec3(0, 0, 0.1));
  EXPECT_GT(detect_features(g, 40, /*min_spur_edges=*/1).bone_edges.size(), 0u);
  EXPECT_EQ(detect_features(g, 40).bone_edges.size(), 0u);
}

TEST(FeatureDetection, FeaturesShorterThanTheMinimumLengthAreDropped) {
  // A tent: one fold along x = 0.5 from border to border (8 edges, length 1, both ends free).
  const Mesh tent = test::grid(8, 1.0, [](double x, double) { return std::abs(x - 0.5); });
  EXPECT_EQ(detect_features(tent, 40).bone_edges.size(), 8u);
  EXPECT_EQ(detect_features(tent, 40, kDefaultMinSpurEdges, 0.9).bone_edges.size(), 8u);
  EXPECT_EQ(detect_features(tent, 40, kDefaultMinSpurEdges, 1.1).bone_edges.size(), 0u);
  // The cube's edges form one network without free ends (length 12): only its total counts.
  const Mesh cube = test::cube(4);
  EXPECT_EQ(detect_features(cube, 40, kDefaultMinSpurEdges, 11.9).bone_edges.size(), 48u);
  EXPECT_EQ(detect_features(cube, 40, kDefaultMinSpurEdges, 12.1).bone_edges.size(), 0u);
  FeatureOptions o;
  o.min_length = -1;
  EXPECT_THROW(select_features(cube, o), InputError);
}

TEST(FeatureDetection, ACreaseAlongASliverDoesNotDetourThroughItsTip) {
  // block.obj: the sliver (944, 1003, 1008) lies along a crease; its noisy normal makes the edges
  // to its tip 1008 sharp (66 and 56 degrees) and the crease's own edge 944-1003 not (24).
  const Mesh block = load_mesh(test::shared_mesh("block.obj")).mesh;
  const SkeletonSpec spec = detect_features(block, kDefaultFeatureAngle);
  auto has = [&](int a, int b) {
    return std::find(spec.bone_edges.begin(), spec.bone_edges.end(), std::pair(a, b)) !=
               spec.bone_edges.end() ||
           std::find(spec.bone_edges.begin(), spec.bone_edges.end(), std::pair(b, a)) !=
               spec.bone_edges.end();
  };
  EXPECT_TRUE(has(944, 1003));
  EXPECT_FALSE(has(944, 1008));
  EXPECT_FALSE(has(1003, 1008));
}

namespace {
// A strip of 8 x 8 quads whose profile in x turns by 85 degrees in two creases: flat, a bevel
// of width w at 45 degrees from x = 0.5, then steep (85 degrees).
Mesh beveled_fold(double w) {
  const std::vector<double> xs = {0, 0.125, 0.25, 0.375, 0.5, 0.5 + w, 0.625, 0.75, 0.875};
  auto z = [&](double x) {
    if (x <= 0.5) return 0.0;
    if (x <= 0.5 + w) return x - 0.5;
    return w + (x - 0.5 - w) * std::tan(85 * M_PI / 180);
  };
  Mesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= 8; ++j)
    for (double x : xs) v.push_back(m.add_vertex(Vec3(x, j / 8.0, z(x))));
  const int n = static_cast<int>(xs.size());
  for (int j = 0; j < 8; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      m.add_face(v[j * n + i], v[j * n + i + 1], v[(j + 1) * n + i + 1]);
      m.add_face(v[j * n + i], v[(j + 1) * n + i + 1], v[(j + 1) * n + i]);
    }
  return m;
}
}  // namespace

TEST(FeatureDetection, TwinCreasesOfANarrowBevelBecomeOneLine) {
  // 0.002 wide next to 0.125 faces: one feature; the 45-degree crease (the stronger) stays.
  const Mesh narrow = beveled_fold(0.002);
  const SkeletonSpec one = detect_features(narrow, 30);
  ASSERT_EQ(one.bone_edges.size(), 8u);
  for (auto [a, b] : one.bone_edges) {
    EXPECT_DOUBLE_EQ(narrow.point(VertexHandle(a))[0], 0.5);
    EXPECT_DOUBLE_EQ(narrow.point(VertexHandle(b))[0], 0.5);
  }
  // A chamfer almost as wide as the faces beside it is two creases.
  EXPECT_EQ(detect_features(beveled_fold(0.06), 30).bone_edges.size(), 16u);
}

TEST(SkeletonFile, RoundTripAndErrors) {
  const Mesh cube = test::cube(2);
  SkeletonSpec spec = detect_features(cube, 40);
  spec.corners = {3};
  const std::string path = ::testing::TempDir() + "/cube-skeleton.json";
  write_skeleton_file(path, spec, cube.n_vertices());
  const SkeletonSpec back = read_skeleton_file(path, cube.n_vertices());
  EXPECT_EQ(back.bone_edges, spec.bone_edges);
  EXPECT_EQ(back.corners, spec.corners);

  const std::size_t n = cube.n_vertices();
  EXPECT_NE(test::error_of([&] { read_skeleton_file(path, n + 1); }).find("vertices"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { parse_skeleton_json("{", "s.json", n); }).find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              parse_skeleton_json(R"({"bone_edges": [[0]]})", "s.json", n);
            }).find("bone_edges[0] is not a pair"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              parse_skeleton_json(R"({"corners": [99999]})", "s.json", n);
            }).find("corners[0] = 99999 is out of range"),
            std::string::npos);
  // A pair that is not an edge of D: named when the skeleton is built.
  const Domain d(cube);
  SkeletonSpec bad;
  bad.bone_edges = {{0, static_cast<int>(n) - 1}};
  EXPECT_NE(test::error_of([&] { DomainSkeleton(d, bad); }).find("is not an edge of the mesh"),
            std::string::npos);
}

TEST(Skeleton, BoneEdgesNeverFlipAndCornersNeverCollapse) {
  const Mesh cube = test::cube(3);
  Remesher r(cube, feature_params(cube, 1.0));
  const Mesh& m = r.mesh();
  std::size_t bone_flips = 0, corner_collapses = 0, tried = 0;
  for (auto e : m.edges()) {
    if (!r.skeleton().is_bone(e) || !m.is_flip_ok(e)) continue;
    ++tried;
    bone_flips += r.dynamic().flip(e);
  }
  for (auto h : m.halfedges()) {
    if (r.skeleton().role(m.from_vertex_handle(h)) != SkeletonRole::Corner) continue;
    if (!const_cast<Mesh&>(m).is_collapse_ok(h)) continue;
    ++tried;
    corner_collapses += r.dynamic().collapse(h);
  }
  EXPECT_GT(tried, 0u);
  EXPECT_EQ(bone_flips, 0u);
  EXPECT_EQ(corner_collapses, 0u);
}

TEST(Skeleton, CubeKeepsCornersAndChainsAtThreeScales) {
  const Mesh cube = test::cube(6);
  for (double factor : {0.5, 1.0, 4.0}) remesh_and_check(cube, factor, 4, "cube");
}

TEST(Skeleton, FandiskKeepsCornersAndChainsAtThreeScales) {
  const Mesh fandisk = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  for (double factor : {0.5, 1.0, 4.0}) remesh_and_check(fandisk, factor, 3, "fandisk");
}

TEST(Skeleton, GivenM0IsClassifiedByReachability) {
  const Mesh cube = test::cube(6);
  Remesher first(cube, feature_params(cube, 1.5));
  for (int i = 0; i < 3; ++i) first.step();
  // Hand the remesh and its link to a new remesher: its skeleton must be found again.
  const Mesh m0 = first.result();
  std::vector<LinkPoint> link;
  for (auto v : first.mesh().vertices()) link.push_back(first.link(v));
  Remesher second(cube, m0, link, feature_params(cube, 1.5));
  EXPECT_EQ(second.skeleton().num_bone_edges(), first.skeleton().num_bone_edges());
  EXPECT_EQ(second.skeleton().num_corners(), first.skeleton().num_corners());
  EXPECT_EQ(topology_of_remesh(second), topology_of_remesh(first));
}

TEST(Skeleton, EditsBetweenStepsTakeEffect) {
  const Mesh cube = test::cube(6);
  Remesher r(cube, feature_params(cube, 1.0));
  r.step();
  // Pin a free vertex: it no longer moves.
  VertexHandle pinned;
  for (auto v : r.mesh().vertices())
    if (r.skeleton().role(v) == SkeletonRole::Free) pinned = v;
  ASSERT_TRUE(pinned.is_valid());
  r.skeleton().set_user_corner(pinned, true);
  const Vec3 at = r.mesh().point(pinned);
  for (int i = 0; i < 2; ++i) r.step();
  ASSERT_FALSE(r.mesh().status(pinned).deleted());
  EXPECT_EQ(r.mesh().point(pinned), at);

  // Remove the bones of D: M's skeleton shrinks to nothing; add them back: it returns.
  const std::size_t bones = r.skeleton().num_bone_edges();
  const SkeletonSpec features = r.domain_skeleton().feature_spec();
  r.edit_skeleton({}, features);
  EXPECT_EQ(r.skeleton().num_bone_edges(), 0u);
  r.edit_skeleton(features, {});
  EXPECT_EQ(r.skeleton().num_bone_edges(), bones);
  r.step();
  expect_corners_kept(r, "after edits");

  // A bad edit is refused with the pair named, and changes nothing.
  SkeletonSpec bad;
  bad.bone_edges = {{0, 0}};
  EXPECT_NE(test::error_of([&] { r.edit_skeleton(bad, {}); }).find("(0, 0)"), std::string::npos);
  EXPECT_EQ(r.skeleton().num_bone_edges(), bones);
}

TEST(Skeleton, FeaturesCliWritesTheSkeletonAndRemeshUsesIt) {
  const std::string dir = ::testing::TempDir();
  const std::string cube_path = dir + "/cube6.off", skel = dir + "/cube6.json";
  write_mesh(test::cube(6), cube_path);
  auto [code, out] = test::run_cli("features " + cube_path + " " + skel);
  ASSERT_EQ(code, 0) << out;
  const SkeletonSpec spec = read_skeleton_file(skel, test::cube(6).n_vertices());
  EXPECT_EQ(spec.bone_edges.size(), 12u * 6u);
  const std::string stats = dir + "/cube6-stats.json";
  std::tie(code, out) =
      test::run_cli("remesh " + cube_path + " " + dir + "/cube6-out.off" +
                    " --target-edge-rel 1 --iterations 3 --features " + skel + " --stats " + stats);
  ASSERT_EQ(code, 0) << out;
  std::ifstream in(stats);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["remesh"]["skeleton"]["corners"], 8);
  EXPECT_EQ(j["feature_fidelity"]["missed"], 0);
  // A file made for another mesh is refused with exit 2 and named.
  write_mesh(test::cube(3), dir + "/cube3.off");
  std::tie(code, out) = test::run_cli("remesh " + dir + "/cube3.off " + dir + "/x.off" +
                                      " --target-edge-rel 1 --features " + skel);
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find(skel), std::string::npos) << out;
}

TEST(FeatureFidelity, FeaturesOffMissesCreasesFeaturesOnKeepsThem) {
  const Mesh cube = test::cube(6);
  QualityOptions qo;
  qo.feature_angle = 40;
  RemeshParams off = feature_params(cube, 3.0);
  off.skeleton = {};
  Remesher without(cube, off), with(cube, feature_params(cube, 3.0));
  for (int i = 0; i < 4; ++i) without.step(), with.step();
  const auto q_off = quality(cube, without.result(), std::nullopt, qo);
  const auto q_on = quality(cube, with.result(), std::nullopt, qo);
  ASSERT_TRUE(q_off.feature_fidelity && q_on.feature_fidelity);
  EXPECT_GT(q_off.feature_fidelity->percent_missed, 10.0);
  EXPECT_EQ(q_on.feature_fidelity->missed, 0u);
  EXPECT_GT(q_on.feature_fidelity->samples, 1000u);  // 12 unit edges every 1/1000 of sqrt(3)
}

TEST(FeatureSnapping, RecoversCubeCreasesFromAFeaturesOffRemesh) {
  const Mesh cube = test::cube(10);
  RemeshParams p = feature_params(cube, 1.3);
  p.skeleton = {};  // features off: the remesh cuts the cube's edges
  Remesher r(cube, p);
  for (int i = 0; i < 3; ++i) r.step();
  QualityOptions qo;
  qo.feature_angle = 40;
  const double before =
      quality(cube, r.result(), std::nullopt, qo).feature_fidelity->percent_missed;
  const SnapReport report = r.snap_features();
  test::expect_link_valid(r, "after snapping");
  test::expect_manifold(r.mesh(), "after snapping");
  const QualityReport after = quality(cube, r.result(), std::nullopt, qo);
  EXPECT_GT(before, 90.0);
  // Measured: 19.6 % before skeleton recovery joined the snapping (its skeleton seeding is an
  // edit).
  EXPECT_LT(after.feature_fidelity->percent_missed, 40.0);
  EXPECT_GT(report.snapped_to_edge, 40u);
  EXPECT_GE(report.snapped_to_corner, 4u);
  EXPECT_GT(r.skeleton().num_bone_edges(), 0u);
  EXPECT_EQ(after.fold_overs, 0u);
  EXPECT_TRUE(after.topology_matches);
  // The seeded skeleton holds under further remeshing: M's corners stay put.
  std::vector<std::pair<VertexHandle, Vec3>> corners;
  for (auto v : r.mesh().vertices())
    if (r.skeleton().role(v) == SkeletonRole::Corner) corners.emplace_back(v, r.mesh().point(v));
  r.step();
  for (const auto& [v, at] : corners) EXPECT_EQ(r.mesh().point(v), at);
}

// Fandisk, remeshed with features off and then snapped: the creases meeting at a junction
// reach it (ridge_closing.h), the junction becomes a corner of the seeded skeleton, and recovery
// puts a vertex exactly on it, splitting M's triangle over it when its corners all lie on the
// skeleton already. Measured: 0.6 % of the samples missed right after snapping (1.4 % before
// gaps were closed and corners split; the target is at most 1 %).
TEST(FeatureSnapping, FandiskCreasesReachTheirJunctions) {
  const Mesh fandisk = load_mesh(test::shared_mesh("fandisk.obj")).mesh;
  RemeshParams p = feature_params(fandisk, 1.0);
  p.skeleton = {};
  Remesher r(fandisk, p);
  for (int i = 0; i < 3; ++i) r.step();
  const SnapReport report = r.snap_features();
  EXPECT_GT(report.gap_edges, 0u);
  test::expect_link_valid(r, "after snapping");
  test::expect_manifold(r.mesh(), "after snapping");
  // Measured: 2 of the seeded skeleton's corners have a vertex of M on them but not as a corner
  // (one of their creases is not followed by a bone edge of M there).
  const CornerCheck corners = check_corners(r);
  EXPECT_GT(corners.corners, 10u);
  EXPECT_LE(corners.missing.size(), 2u);
  EXPECT_EQ(corners.moved, 0u);
  QualityOptions qo;
  qo.feature_angle = 40;
  const QualityReport after = quality(fandisk, r.result(), std::nullopt, qo);
  EXPECT_LT(after.feature_fidelity->percent_missed, 1.0);
  EXPECT_TRUE(after.topology_matches);
}

// Ridge chains cut short of a cube corner are joined again along the crease, and a short chain
// in the middle of a crease, whose walks reach nothing within their reach, gains nothing.
TEST(RidgeClosing, JoinsChainsCutShortOfACornerAndLeavesLoneChains) {
  const Mesh cube = test::cube(10);
  const Domain d(cube);
  const CurvatureField field(d);
  std::vector<std::pair<int, int>> all = detect_features(cube, 40).bone_edges;
  auto key = [](std::pair<int, int> e) {
    return std::pair<int, int>(std::min(e.first, e.second), std::max(e.first, e.second));
  };
  std::set<std::pair<int, int>> full;
  for (auto e : all) full.insert(key(e));
  // Cut the first two edges from one corner along each of its three creases.
  const Mesh& m = d.mesh();
  int corner = -1;
  for (auto v : m.vertices()) {
    int n = 0;
    for (auto w : m.vv_range(v)) n += full.count(key({v.idx(), w.idx()}));
    if (n == 3) {
      corner = v.idx();
      break;
    }
  }
  ASSERT_GE(corner, 0);
  std::set<int> near{corner};
  for (auto w : m.vv_range(VertexHandle(corner)))
    if (full.count(key({corner, w.idx()}))) near.insert(w.idx());
  std::vector<std::pair<int, int>> cut;
  for (auto e : all)
    if (!(near.count(e.first) && near.count(e.second)) &&
        !(e.first == corner || e.second == corner))
      cut.push_back(e);
  std::vector<std::pair<int, int>> bones;
  for (auto e : cut)
    if (!(near.count(e.first) || near.count(e.second))) bones.push_back(e);
  ASSERT_EQ(bones.size() + 6, all.size());
  const std::size_t added = close_ridge_gaps(m, field, bones);
  EXPECT_EQ(added, 6u);
  std::set<std::pair<int, int>> closed;
  for (auto e : bones) closed.insert(key(e));
  EXPECT_EQ(closed, full);

  // A lone chain of two edges in the middle of a crease: the corner's first crease, walked to
  // its fourth to sixth vertices (ten edges per crease on this cube).
  std::vector<int> chain{corner};
  while (chain.size() < 7) {
    const int at = chain.back(), before = chain.size() > 1 ? chain[chain.size() - 2] : -1;
    for (auto w : m.vv_range(VertexHandle(at)))
      if (w.idx() != before && full.count(key({at, w.idx()}))) {
        chain.push_back(w.idx());
        break;
      }
  }
  std::vector<std::pair<int, int>> lone{{chain[4], chain[5]}, {chain[5], chain[6]}};
  EXPECT_EQ(close_ridge_gaps(m, field, lone, 3), 0u);
}

// A skeleton added by an edit to a remesh that does not follow it (features off: M cuts the
// cube's edges) takes effect everywhere: recovery puts vertices on D's corners and bones, and
// the remesh keeps them there.
TEST(SkeletonRecovery, EditOnAFeaturesOffRemeshTakesEffectEverywhere) {
  const Mesh cube = test::cube(10);
  RemeshParams p = feature_params(cube, 1.3);
  const SkeletonSpec features = p.skeleton;
  p.skeleton = {};
  Remesher r(cube, p);
  for (int i = 0; i < 3; ++i) r.step();
  QualityOptions qo;
  qo.feature_angle = 40;
  const double before =
      quality(cube, r.result(), std::nullopt, qo).feature_fidelity->percent_missed;
  r.edit_skeleton(features, {});
  test::expect_link_valid(r, "after recovery");
  test::expect_manifold(r.mesh(), "after recovery");
  expect_corners_kept(r, "after recovery");
  for (int i = 0; i < 3; ++i) r.step();
  expect_corners_kept(r, "after three more steps");
  test::expect_link_valid(r, "after three more steps");
  const QualityReport after = quality(cube, r.result(), std::nullopt, qo);
  EXPECT_GT(before, 90.0);
  // Measured: 1.47 % right after the edit, 0 % after two steps, 1.45 % after three (one gap: two
  // vertices whose move onto the bone was refused by the fold test leave a chain end). Features
  // off: > 90 %; snapping on the same start: 19.6 %.
  EXPECT_LT(after.feature_fidelity->percent_missed, 2.0);
  EXPECT_EQ(after.fold_overs, 0u);
  EXPECT_TRUE(after.topology_matches);
  EXPECT_GE(after.result.min_angle, 20.0);
}
