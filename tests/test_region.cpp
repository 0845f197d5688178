// Region-restricted remeshing (core/region.h, thesis 4.1): outside the region nothing changes to
// the bit, inside the remesh follows the target, the mesh stays manifold and connected.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstring>
#include <fstream>
#include <set>

#include "core/domain.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/region_param.h"
#include "core/remesher.h"
#include "core/vertex_set_file.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

struct Snapshot {
  std::vector<VertexHandle> vertices;
  std::vector<Vec3> points;
};

// The vertices of M outside the ball (they must never change).
Snapshot outside_ball(const Remesher& r, const Vec3& c, double radius) {
  Snapshot s;
  for (auto v : r.mesh().vertices())
    if ((r.mesh().point(v) - c).norm() > radius) {
      s.vertices.push_back(v);
      s.points.push_back(r.mesh().point(v));
    }
  return s;
}

void expect_unchanged(const Remesher& r, const Snapshot& s) {
  std::size_t changed = 0;
  for (std::size_t i = 0; i < s.vertices.size(); ++i) {
    const auto v = s.vertices[i];
    if (r.mesh().status(v).deleted() || std::memcmp(&r.mesh().point(v), &s.points[i], sizeof(Vec3)))
      ++changed;
  }
  EXPECT_EQ(changed, 0u) << "of " << s.vertices.size() << " vertices outside the region";
}

// Refinement (half the mean edge) inside a ball around vertex `center` of m.
RemeshParams refine_in_ball(const Mesh& m, int center, double radius_of_diagonal) {
  const Domain d(m);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.5 * d.mean_edge_length());
  p.region.center = m.point(VertexHandle(center));
  p.region.radius = radius_of_diagonal * d.bbox_diagonal();
  return p;
}

}  // namespace

TEST(Region, BallRefinesInsideAndLeavesTheRestBitForBit) {
  Mesh kitten = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const Domain d(kitten);
  const Vec3 c = kitten.point(VertexHandle(0));
  const double radius = 0.15 * d.bbox_diagonal();
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.5 * d.mean_edge_length());  // refine inside
  p.region.center = c;
  p.region.radius = radius;
  Remesher r(kitten, p);
  const Snapshot before = outside_ball(r, c, radius);
  ASSERT_GT(before.vertices.size(), 100u);
  const std::size_t faces_before = r.num_faces();
  Remesher::RunOptions run;
  run.max_iterations = 4;
  r.run(run);
  expect_unchanged(r, before);
  EXPECT_GT(r.num_faces(), faces_before + 100);  // the region was refined
  test::expect_manifold(r.result(), "region remesh");
  const TopologySummary a = topology_summary(kitten), b = topology_summary(r.result());
  EXPECT_EQ(a.euler_characteristic, b.euler_characteristic);
  EXPECT_EQ(a.components, b.components);
  EXPECT_EQ(a.boundary_loops, b.boundary_loops);
}

TEST(Region, FaceSetCoarsensInsideOnly) {
  Mesh g = test::grid(16, 1.0, [](double x, double y) { return 0.1 * std::sin(3 * x + y); });
  const Domain d(g);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(2.5 * d.mean_edge_length());  // coarsen inside
  for (int f = 0; f < d.num_faces(); ++f)
    if (d.centroid(f)[0] < 0.5) p.region.faces.push_back(f);
  Remesher r(g, p);
  std::vector<Vec3> right;
  std::vector<VertexHandle> right_v;
  for (auto v : r.mesh().vertices())
    if (r.mesh().point(v)[0] > 0.5 + 1e-9) right_v.push_back(v), right.push_back(r.mesh().point(v));
  Remesher::RunOptions run;
  run.max_iterations = 4;
  r.run(run);
  for (std::size_t i = 0; i < right_v.size(); ++i) {
    ASSERT_FALSE(r.mesh().status(right_v[i]).deleted());
    EXPECT_EQ(r.mesh().point(right_v[i]), right[i]);
  }
  EXPECT_LT(r.num_faces(), std::size_t(d.num_faces()));
  test::expect_manifold(r.result(), "face-set region");
}

TEST(Region, BadRegionsAreRefused) {
  Mesh g = test::flat_grid(2);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.5);
  p.region.faces = {0, 99};
  EXPECT_NE(test::error_of([&] { Remesher r(g, p); }).find("region face 99"), std::string::npos);
  p.region.faces.clear();
  p.region.center = Vec3(0, 0, 0);
  p.region.radius = -1;
  EXPECT_NE(test::error_of([&] { Remesher r(g, p); }).find("radius"), std::string::npos);
  const std::string in = test::shared_mesh("kitten.off");
  EXPECT_EQ(
      test::run_cli("remesh " + in + " /tmp/region_bad.off --target-edge 1 --region-ball 1,2,x,4")
          .first,
      2);
  EXPECT_EQ(
      test::run_cli("remesh " + in + " /tmp/region_bad.off --target-edge 1 --region-ball 1,2,3")
          .first,
      2);
}

// `remesh --region-faces FILE`: the region as a file of D faces. Every input vertex none of whose
// faces is in the region comes out at its position to the bit; inside, the remesh refines.
TEST(Region, CommandRemeshesOnlyTheFacesOfItsFile) {
  const std::string in = test::shared_mesh("kitten.off");
  const Mesh kitten = load_mesh(in).mesh;
  const Domain d(kitten);
  std::vector<char> in_region(d.num_faces(), 0);
  const std::string faces = "/tmp/region_faces_test.txt";
  {
    std::ofstream out(faces);
    out << "# faces left of x = " << d.centroid(0)[0] << "\n";
    for (int f = 0; f < d.num_faces(); ++f)
      if (d.centroid(f)[0] < d.centroid(0)[0]) {
        in_region[f] = 1;
        out << f << "\n";
      }
  }
  const std::string result = "/tmp/region_faces_test.off";
  const double l = 0.5 * d.mean_edge_length();
  const auto [code, output] =
      test::run_cli("remesh " + in + " " + result + " --target-edge " + std::to_string(l) +
                    " --iterations 3 --region-faces " + faces + " --features none");
  ASSERT_EQ(code, 0) << output;
  const Mesh m = load_mesh(result).mesh;
  std::set<std::array<double, 3>> points;
  for (auto v : m.vertices()) points.insert({m.point(v)[0], m.point(v)[1], m.point(v)[2]});
  std::size_t outside = 0, moved = 0;
  for (auto v : kitten.vertices()) {
    bool touches = false;
    for (auto f : kitten.vf_range(v)) touches = touches || in_region[f.idx()];
    if (touches) continue;
    ++outside;
    const Vec3& p = kitten.point(v);
    if (!points.count({p[0], p[1], p[2]})) ++moved;
  }
  EXPECT_GT(outside, 500u);
  EXPECT_EQ(moved, 0u) << "of " << outside << " vertices outside the region";
  EXPECT_GT(m.n_faces(), kitten.n_faces() + 500);  // the region was refined
  test::expect_manifold(m, "--region-faces");
}

TEST(Region, CommandRefusesBadFaceFiles) {
  const std::string in = test::shared_mesh("kitten.off");
  const std::string cmd = "remesh " + in + " /tmp/region_bad.off --target-edge 1 ";
  const std::string file = "/tmp/region_bad_faces.txt";
  std::ofstream(file) << "0\n1\n999999\n";
  auto [code, output] = test::run_cli(cmd + "--region-faces " + file);
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find(file + ":3: face 999999 is out of range"), std::string::npos) << output;
  std::ofstream(file) << "[0, 1.5]";
  std::tie(code, output) = test::run_cli(cmd + "--region-faces " + file);
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("indices[1] is not an integer face index"), std::string::npos) << output;
  std::tie(code, output) = test::run_cli(cmd + "--region-faces /tmp/no_such_faces.txt");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("cannot open the face set file"), std::string::npos) << output;
  std::ofstream(file) << "0\n";
  std::tie(code, output) = test::run_cli(cmd + "--region-faces " + file + " --region-ball 0,0,0,1");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("not both"), std::string::npos) << output;
  EXPECT_EQ(parse_face_set("2\n 0 # zero\n", "f.txt", 3).indices, (std::vector<int>{2, 0}));
}

// The faces a focused step works on (region_faces) hold the link face of every vertex inside the
// region, after remeshing too: for a ball, every M vertex within the radius.
TEST(Region, RegionFacesHoldEveryInsideVertexsLinkFace) {
  Mesh kitten = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const Domain d(kitten);
  const RemeshParams p = refine_in_ball(kitten, 0, 0.15);
  const std::vector<int> faces = region_faces(d, p.region);
  std::vector<char> listed(d.num_faces(), 0);
  for (int f : faces) listed[f] = 1;
  EXPECT_LT(faces.size(), std::size_t(d.num_faces()));
  Remesher r(kitten, p);
  Remesher::RunOptions run;
  run.max_iterations = 3;
  r.run(run);
  std::size_t inside = 0;
  for (auto v : r.mesh().vertices()) {
    if ((r.mesh().point(v) - *p.region.center).norm() > p.region.radius) continue;
    ++inside;
    EXPECT_TRUE(listed[r.link(v).face]) << "vertex " << v.idx() << " on D face " << r.link(v).face;
  }
  EXPECT_GT(inside, 100u);
  const RegionSpec set{{3, 1, 2}, std::nullopt, 0};
  EXPECT_EQ(region_faces(d, set), (std::vector<int>{3, 1, 2}));
}

// The faster path of thesis 4.1 (not faster here, README): one map for the whole region. The
// region still changes alone, the map serves most relaxations inside it, and the remesh is as
// good as with local maps.
TEST(Region, WholeRegionMapServesTheRegionAndKeepsTheRestBitForBit) {
  Mesh fertility = load_mesh(test::shared_mesh("fertility.off")).mesh;
  const RemeshParams p = refine_in_ball(fertility, 500, 0.08);
  Remesher whole(fertility, p);
  whole.reset_focus();
  ASSERT_TRUE(whole.use_region_map());
  EXPECT_TRUE(whole.uses_region_map());
  Remesher local(fertility, p);
  local.reset_focus();
  const Snapshot before = outside_ball(whole, *p.region.center, p.region.radius);
  ASSERT_GT(before.vertices.size(), 1000u);
  std::size_t fixed_hits = 0, hits = 0;
  for (int i = 0; i < 4; ++i) {
    const ChangeSet cs = whole.step();
    fixed_hits += cs.counts.fixed_map_hits;
    hits += cs.counts.cache_hits;
    EXPECT_EQ(local.step().counts.fixed_map_hits, 0u);
    test::expect_link_valid(whole, "whole-region map, step " + std::to_string(i + 1));
  }
  EXPECT_GT(fixed_hits, hits / 2) << "the region's map serves most relaxations";
  expect_unchanged(whole, before);
  EXPECT_GT(whole.num_faces(), fertility.n_faces() + 300);  // the region was refined
  test::expect_manifold(whole.result(), "whole-region map");
  // As good as the local maps inside the ball (measured: Q 0.850 against 0.840).
  auto mean_q_inside = [&](const Remesher& r) {
    const Mesh m = r.result();
    double sum = 0;
    int n = 0;
    for (auto f : m.faces()) {
      bool in = true;
      for (auto v : m.fv_range(f))
        in = in && (m.point(v) - *p.region.center).norm() < p.region.radius;
      if (in) sum += face_figures(m, f).quality, ++n;
    }
    return sum / std::max(n, 1);
  };
  EXPECT_GT(mean_q_inside(whole), mean_q_inside(local) - 0.02);
  EXPECT_EQ(quality(fertility, whole.result(), std::nullopt).fold_overs, 0u);
}

// A region whose faces are no disk (a ball around kitten's tail cuts a tube out of it) has no map
// of its own: the steps relax in local maps. A new region gets a map built for it.
TEST(Region, WholeRegionMapFallsBackAndFollowsTheRegion) {
  Mesh kitten = load_mesh(test::shared_mesh("kitten.off")).mesh;
  Remesher r(kitten, refine_in_ball(kitten, 0, 0.15));
  r.reset_focus();
  EXPECT_FALSE(r.use_region_map());
  EXPECT_FALSE(r.uses_region_map());
  EXPECT_EQ(r.step().counts.fixed_map_hits, 0u);
  RegionSpec none;
  r.set_region(none);
  EXPECT_FALSE(r.use_region_map()) << "no region, no map";

  Mesh fertility = load_mesh(test::shared_mesh("fertility.off")).mesh;
  const Domain fd(fertility);
  Remesher f(fertility, refine_in_ball(fertility, 500, 0.08));
  ASSERT_TRUE(f.use_region_map());
  const RegionSpec tube{{}, fertility.point(VertexHandle(3000)), 0.05 * fd.bbox_diagonal()};
  f.set_region(tube);  // no disk there: local maps, but the next region gets a map again
  EXPECT_FALSE(f.uses_region_map());
  const RegionSpec elsewhere{{}, fertility.point(VertexHandle(2000)), 0.05 * fd.bbox_diagonal()};
  f.set_region(elsewhere);
  f.reset_focus();
  EXPECT_TRUE(f.uses_region_map());
  const Snapshot before = outside_ball(f, *elsewhere.center, elsewhere.radius);
  EXPECT_GT(f.step().counts.fixed_map_hits, 100u) << "the new region's map serves it";
  expect_unchanged(f, before);
  const auto [code, output] =
      test::run_cli("remesh " + test::shared_mesh("fertility.off") +
                    " /tmp/region_map_test.off --target-edge-rel 1 --region-map whole");
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("--region-map whole needs a region"), std::string::npos) << output;
}

// The map's anisotropy against a reference worked out another way: the metric G of each face
// from its edge lengths alone (w^T G w = |D edge|^2 for the three plane edges w, a 3x3 solve),
// its singular-value ratio from Eigen's SVD of G. 1 for a plane (every face keeps its shape),
// more where a curved region is flattened.
TEST(Region, MapAnisotropyIsTheMeanRatioOfTheMapsSingularValues) {
  auto reference = [](const Domain& d, const LocalParam& map) {
    double weighted = 0, area = 0;
    for (int i = 0; i < map.num_faces(); ++i) {
      Vec2 t[3];
      map.triangle(i, t);
      const auto& c = d.corners(map.domain_face(i));
      Eigen::Matrix3d a;
      Eigen::Vector3d lengths;
      for (int k = 0; k < 3; ++k) {
        const Vec2 w = t[(k + 1) % 3] - t[k];
        a.row(k) << w[0] * w[0], 2 * w[0] * w[1], w[1] * w[1];
        lengths(k) = (d.point(c[(k + 1) % 3]) - d.point(c[k])).sqrnorm();
      }
      const Eigen::Vector3d g = a.fullPivLu().solve(lengths);
      Eigen::Matrix2d metric;
      metric << g(0), g(1), g(1), g(2);
      const Eigen::JacobiSVD<Eigen::Matrix2d> svd(metric);  // singular values of J, squared
      weighted +=
          d.area(map.domain_face(i)) * std::sqrt(svd.singularValues()(0) / svd.singularValues()(1));
      area += d.area(map.domain_face(i));
    }
    return weighted / area;
  };
  auto region_map = [](const Domain& d, Vec3 center, double radius) {
    const RegionSpec ball{{}, center, radius};
    LocalParamResult r = build_region_map(d, region_faces(d, ball));
    EXPECT_TRUE(r.param);
    return std::move(r.param);
  };
  const Domain flat(test::grid(20, 1.0, [](double x, double y) { return 0.3 * x - 0.2 * y; }));
  const auto plane = region_map(flat, Vec3(0.5, 0.5, 0.05), 0.3);
  ASSERT_TRUE(plane);
  EXPECT_NEAR(map_anisotropy(flat, *plane), 1.0, 1e-9);

  const Domain dome(test::grid(20, 1.0, [](double x, double y) {
    return 1.5 - 2 * ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5));
  }));
  const auto curved = region_map(dome, Vec3(0.5, 0.5, 1.5), 0.5);
  ASSERT_TRUE(curved);
  ASSERT_NE(curved->kind(), LocalParam::Kind::Projection);
  const double a = map_anisotropy(dome, *curved);
  EXPECT_GT(a, 1.02);
  EXPECT_NEAR(a, reference(dome, *curved), 1e-9 * a);

  const Domain fertility(load_mesh(test::shared_mesh("fertility.off")).mesh);
  const auto ball = region_map(fertility, fertility.point(500), 0.08 * fertility.bbox_diagonal());
  ASSERT_TRUE(ball);
  EXPECT_NEAR(map_anisotropy(fertility, *ball), reference(fertility, *ball), 1e-9);
}

// --region-map auto: the region's map where it keeps D's shapes (bunny's ball, anisotropy 1.14),
// local maps where it stretches them (fertility's, 1.48: its M needed more mending, slower than
// the local maps), and the choice follows a new region.
TEST(Region, AutoRegionMapTakesTheRegionsMapOnlyWhereItKeepsTheShapes) {
  Mesh fertility = load_mesh(test::shared_mesh("fertility.off")).mesh;
  Remesher curved(fertility, refine_in_ball(fertility, 500, 0.08));
  curved.reset_focus();
  EXPECT_TRUE(curved.use_region_map()) << "the map exists";
  EXPECT_FALSE(curved.use_region_map(kRegionMapMaxAnisotropy)) << "but stretches D's triangles";
  EXPECT_FALSE(curved.uses_region_map());
  EXPECT_EQ(curved.step().counts.fixed_map_hits, 0u);

  Mesh bunny = load_mesh(test::shared_mesh("bunny.off")).mesh;
  const Domain bd(bunny);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(bd.mean_edge_length());
  p.region.center = bunny.point(VertexHandle(1000));
  p.region.radius = 0.05 * bd.bbox_diagonal();
  Remesher gentle(bunny, p);
  gentle.reset_focus();
  ASSERT_TRUE(gentle.use_region_map(kRegionMapMaxAnisotropy));
  EXPECT_GT(gentle.step().counts.fixed_map_hits, 100u);
  // A new region is judged again with the bound of the last call.
  const RegionSpec same{
      {}, fertility.point(VertexHandle(500)), 0.08 * Domain(fertility).bbox_diagonal()};
  curved.set_region(same);
  EXPECT_FALSE(curved.uses_region_map()) << "the bound is kept for the next region";
  ASSERT_TRUE(curved.use_region_map());
  curved.set_region(same);
  EXPECT_TRUE(curved.uses_region_map()) << "and so is no bound";

  const auto [code, output] =
      test::run_cli("remesh " + test::shared_mesh("fertility.off") +
                    " /tmp/region_map_auto_test.off --target-edge-rel 1 --region-map auto");
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find("--region-map auto needs a region"), std::string::npos) << output;
}

// The steps' scope is the region: resetting the focus (after new targets, a handle edit or a
// skeleton edit in the service) returns to it instead of to all of M, and follows set_region.
TEST(Region, ResetFocusReturnsToTheRegion) {
  Mesh kitten = load_mesh(test::shared_mesh("kitten.off")).mesh;
  const RemeshParams p = refine_in_ball(kitten, 0, 0.05);
  Remesher r(kitten, p);
  EXPECT_FALSE(r.focused()) << "a new remesher is unfocused";
  r.reset_focus();
  ASSERT_TRUE(r.focused());
  const std::size_t in_region = r.focus_vertices().size();
  EXPECT_GT(in_region, 0u);
  EXPECT_LT(in_region, r.num_vertices() / 2);
  r.focus_on(std::vector<int>{0, 1, 2});  // an edit elsewhere adds to the focus
  r.reset_focus();
  EXPECT_EQ(r.focus_vertices().size(), in_region);
  r.set_region(RegionSpec{});
  r.reset_focus();
  EXPECT_FALSE(r.focused()) << "no region: all of M";
  // With a region, an edit outside it adds no vertex (the focus is the inside), so the edit's
  // faces being dropped shows without one: the edit's focus, then all of M again.
  r.focus_on(std::vector<int>{0, 1, 2});
  ASSERT_TRUE(r.focused());
  EXPECT_LT(r.focus_vertices().size(), r.num_vertices() / 2);
  r.reset_focus();
  EXPECT_FALSE(r.focused()) << "the edit's focus dropped";
  EXPECT_EQ(r.focus_vertices().size(), r.num_vertices());
  r.set_region(p.region);
  r.reset_focus();
  EXPECT_EQ(r.focus_vertices().size(), in_region);
}

// With a region, the steps work on the vertices inside it only: nothing outside may change
// (RegionGuard), so planning moves, flips and mendings there is waste. Before, the focus' two
// rings around the region's faces reached the input's own slivers outside, retried every step
// and pass (bunny, this ball at L = mean edge: 10 steps 0.35 s, now 0.08 s, M the same to the
// byte).
TEST(Region, FocusedStepsWorkOnTheInsideOnly) {
  Mesh bunny = load_mesh(test::shared_mesh("bunny.off")).mesh;
  const RemeshParams p = refine_in_ball(bunny, 1000, 0.05);
  Remesher r(bunny, p);
  r.reset_focus();
  const Vec3 c = *p.region.center;
  auto inside = [&](VertexHandle v) { return (r.mesh().point(v) - c).norm() <= p.region.radius; };
  std::size_t in_ball = 0;
  for (auto v : r.mesh().vertices()) in_ball += inside(v);
  const auto focus = r.focus_vertices();
  EXPECT_EQ(focus.size(), in_ball) << "every vertex inside, and only those";
  for (auto v : focus) EXPECT_TRUE(inside(v)) << "vertex " << v.idx();
  for (auto v : r.mesh().vertices()) EXPECT_EQ(r.in_focus(v), inside(v)) << "vertex " << v.idx();
  const Snapshot before = outside_ball(r, c, p.region.radius);
  const ChangeSet first = r.step();
  // The step counts the vertices it made as active too.
  EXPECT_EQ(first.counts.active_vertices,
            in_ball + first.vertices_added.size() - first.vertices_removed.size());
  EXPECT_GT(first.counts.moves + first.counts.splits, 0u) << "the inside is remeshed";
  for (int i = 0; i < 3; ++i) r.step();
  expect_unchanged(r, before);
  test::expect_link_valid(r, "after 4 steps");
  test::expect_manifold(r.mesh(), "after 4 steps");
}

// The focus' vertices (FocusMembers, kept by the Hub's calls) against a walk over M after each
// step: those whose link point lies on a focus face, and focus_rings rings around them. Without
// a region the focused steps move, split and collapse vertices across the focus' border.
TEST(Region, FocusVerticesFollowTheLinkThroughTheSteps) {
  Mesh bunny = load_mesh(test::shared_mesh("bunny.off")).mesh;
  RemeshParams p = refine_in_ball(bunny, 1000, 0.05);
  const RegionSpec ball = p.region;
  p.region = RegionSpec{};
  Remesher r(bunny, p);
  const std::vector<int> faces = region_faces(r.domain(), ball);
  std::vector<char> in_focus(r.domain().num_faces(), 0);
  for (int f : faces) in_focus[f] = 1;
  r.focus_on(faces);
  auto walked = [&] {
    const Mesh& m = r.mesh();
    std::vector<char> marked(m.n_vertices(), 0);
    std::vector<VertexHandle> front;
    for (auto v : m.vertices())
      if (in_focus[r.link(v).face]) marked[v.idx()] = 1, front.push_back(v);
    for (int ring = 0; ring < r.focus_rings(); ++ring) {
      std::vector<VertexHandle> next;
      for (auto v : front)
        for (auto n : m.vv_range(v))
          if (!marked[n.idx()]) marked[n.idx()] = 1, next.push_back(n);
      front = std::move(next);
    }
    std::vector<VertexHandle> out;
    for (auto v : m.vertices())
      if (marked[v.idx()]) out.push_back(v);
    return out;
  };
  // The same vertices asked one by one (Remesher::in_focus, what a drag's steps ask their seeds).
  auto asked = [&] {
    std::vector<VertexHandle> out;
    for (auto v : r.mesh().vertices())
      if (r.in_focus(v)) out.push_back(v);
    return out;
  };
  std::size_t changed = 0;
  for (int i = 0; i < 4; ++i) {
    const ChangeSet cs = r.step();
    changed += cs.counts.splits + cs.counts.collapses + cs.counts.moves;
    EXPECT_EQ(r.focus_vertices(), walked()) << "after step " << i + 1;
    EXPECT_EQ(asked(), walked()) << "after step " << i + 1;
  }
  EXPECT_GT(changed, 100u);
  for (int rings : {0, 1, 3}) {
    r.set_focus_rings(rings);
    EXPECT_EQ(asked(), walked()) << rings << " rings";
    EXPECT_EQ(r.focus_vertices(), walked()) << rings << " rings";
  }
  r.set_focus_rings(2);
  r.reset_focus();  // no region: all of M
  EXPECT_EQ(r.focus_vertices().size(), r.num_vertices());
  EXPECT_EQ(asked().size(), r.num_vertices());
  r.focus_on(faces);  // the members are found again
  EXPECT_EQ(r.focus_vertices(), walked());
}
