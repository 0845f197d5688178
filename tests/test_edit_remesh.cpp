// Modeling with changing connectivity (thesis 4.4.5): one remesh M kept across edits, D moved
// under it (Remesher::move_domain), incremental steps only near the edit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "core/edit_pipeline.h"
#include "core/edit_remesh.h"
#include "core/errors.h"
#include "core/multires.h"
#include "core/quality.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

constexpr int kN = 30;
constexpr double kRoiRadius = 0.4;

Mesh bumpy_grid() {
  return test::grid(kN, 1.0, [](double x, double y) {
    return 0.01 * std::sin(20 * x) * std::sin(20 * y);  // some detail to carry along
  });
}

// The bumpy grid with its interior vertices shifted in x and y by up to 0.3 spacings
// (deterministic): an irregular D that a relaxation in local maps would reshape.
Mesh jittered_grid() {
  Mesh m = bumpy_grid();
  std::uint32_t state = 12345;
  auto next = [&state] {
    state = state * 1664525u + 1013904223u;
    return double(state >> 8) / double(1u << 24) - 0.5;
  };
  for (auto v : m.vertices()) {
    Vec3 p = m.point(v);
    const double dx = next() * 0.6 / kN, dy = next() * 0.6 / kN;
    if (m.is_boundary(v)) continue;
    p[0] += dx;
    p[1] += dy;
    p[2] = 0.01 * std::sin(20 * p[0]) * std::sin(20 * p[1]);
    m.set_point(v, p);
  }
  return m;
}

double distance_to_centre(const Vec3& p) { return std::hypot(p[0] - 0.5, p[1] - 0.5); }

EditRegion central_region(const Mesh& m) {
  EditRegion region;
  for (auto v : m.vertices()) {
    const double d = distance_to_centre(m.point(v));
    if (d <= kRoiRadius) region.roi.push_back(v.idx());
    if (d <= 0.08) region.handle.push_back(v.idx());
  }
  return region;
}

Eigen::Matrix4d lift(double dz) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(2, 3) = dz;
  return t;
}

Mesh with_positions(Mesh m, const std::vector<Vec3>& p) {
  for (auto v : m.vertices()) m.set_point(v, p[v.idx()]);
  return m;
}

std::vector<Vec3> positions_of(const Mesh& m) {
  std::vector<Vec3> p;
  for (auto v : m.vertices()) p.push_back(m.point(v));
  return p;
}

// M vertices that started as D vertex i keep id i (M starts as a copy of D); those farther than
// `radius` from the edit's centre must be exactly where they were, and alive.
std::size_t far_vertices_changed(const Remesher& r, const Mesh& original, double radius,
                                 std::size_t& far) {
  std::size_t changed = 0;
  far = 0;
  for (auto v : original.vertices()) {
    if (distance_to_centre(original.point(v)) <= radius) continue;
    ++far;
    if (r.mesh().status(v).deleted() || !(r.mesh().point(v) == original.point(v))) ++changed;
  }
  return changed;
}

EditRemeshOptions options_for(EditRemeshApproach approach) {
  EditRemeshOptions o;
  o.approach = approach;
  // 1.15 x the grid spacing: the grid's sides and diagonals (x 1.41) are inside the band, so
  // DCM has nothing to do where the edit stretches nothing.
  o.target_edge = 1.15 / kN;
  return o;
}

RemeshParams params_for_grid() {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(options_for(EditRemeshApproach::Approach1).target_edge);
  return p;
}

TEST(EditRemesh, Approach1AfterALargeLiftHasNoFoldOversGoodAnglesAndUntouchedFarVertices) {
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  MultiresEdit edit(m, region);
  const Mesh edited = with_positions(m, edit.edit(lift(0.8)));  // steep: 0.8 over about 0.3

  EditRemesher er(m, region, options_for(EditRemeshApproach::Approach1));
  const EditRemesher::Update u = er.update(positions_of(edited), 6);
  EXPECT_GT(u.move.changes.vertices_moved.size(), 0u);
  EXPECT_GT(er.prepared_maps(), 0u);   // built at set-up
  EXPECT_GT(u.move.dropped_maps, 0u);  // a steep lift strains them beyond keep_strain
  EXPECT_GT(u.move.rescaled_faces, 0u);
  EXPECT_GT(u.move.strained_faces, 0u);
  for (std::size_t k = 0; k < u.steps.size(); ++k) {
    test::expect_link_valid(er.remesher(), "step " + std::to_string(k));
    test::expect_manifold(er.remesher().mesh(), "step " + std::to_string(k));
  }
  const Mesh remeshed = er.remesher().result();
  const QualityReport q =
      quality(edited, remeshed, options_for(EditRemeshApproach::Approach1).target_edge);
  std::size_t far = 0;
  const double far_radius = kRoiRadius + 5.0 / kN;  // the edit's faces + 2 focus rings + 1
  const std::size_t far_changed = far_vertices_changed(er.remesher(), m, far_radius, far);
  std::printf(
      "approach 1, lift 0.8: min angle %.1f deg edited D, %.1f deg M; %zu fold-overs; Hausdorff "
      "%.2e of the diagonal; %zu -> %zu faces; far vertices changed %zu of %zu\n",
      q.original.min_angle, q.result.min_angle, q.fold_overs, q.hausdorff / q.bbox_diagonal,
      m.n_faces(), remeshed.n_faces(), far_changed, far);
  EXPECT_LT(q.original.min_angle, 20.0);  // the edit did stretch triangles
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_GE(q.result.min_angle, 20.0);
  EXPECT_LT(q.hausdorff / q.bbox_diagonal, 0.01);
  EXPECT_GT(remeshed.n_faces(), m.n_faces());  // the stretched flank got more triangles
  EXPECT_GT(far, 100u);
  EXPECT_EQ(far_changed, 0u);

  // The same steps without a focus do touch the far part (the local maps of the bumpy surface
  // are not at the relaxation's equilibrium), so the check above can fail.
  Remesher global(m, params_for_grid());
  global.step();
  std::size_t far_global = 0;
  EXPECT_GT(far_vertices_changed(global, m, far_radius, far_global), 0u);
}

TEST(EditRemesh, Approach1IdentityEditChangesNothing) {
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  MultiresEdit edit(m, region);
  const std::vector<Vec3> same = positions_of(m);  // identity: D's own positions, to the bit
  for (auto approach : {EditRemeshApproach::Approach1, EditRemeshApproach::Approach2}) {
    EditRemesher er(m, region, options_for(approach));
    const EditRemesher::Update u = er.update(same, 3);
    EXPECT_EQ(u.move.moved_vertices, 0u);
    EXPECT_EQ(u.move.changed_faces, 0u);
    EXPECT_TRUE(u.move.changes.vertices_moved.empty());
    for (const ChangeSet& cs : u.steps) {
      EXPECT_TRUE(cs.vertices_moved.empty() && cs.vertices_added.empty() &&
                  cs.vertices_removed.empty() && cs.faces_added.empty() &&
                  cs.faces_removed.empty());
    }
    const Mesh out = er.remesher().result();
    ASSERT_EQ(out.n_vertices(), m.n_vertices());
    ASSERT_EQ(out.n_faces(), m.n_faces());
    std::size_t differ = 0;
    for (auto v : m.vertices()) differ += !(out.point(v) == m.point(v));
    EXPECT_EQ(differ, 0u);
  }
}

TEST(EditRemesh, MoveDomainRelinksDerivedDataAndRefusesBadInput) {
  const Mesh m = bumpy_grid();
  Remesher r(m, params_for_grid());
  r.step();  // fill the map cache
  const std::vector<Vec3> before = positions_of(r.result());
  EXPECT_THROW(
      r.move_domain(std::vector<int>{int(m.n_vertices())}, std::vector<Vec3>{Vec3(0, 0, 0)}),
      InputError);
  EXPECT_THROW(
      r.move_domain(std::vector<int>{3, 3}, std::vector<Vec3>{Vec3(0, 0, 0), Vec3(0, 0, 0)}),
      InputError);
  EXPECT_THROW(r.move_domain(std::vector<int>{3}, std::vector<Vec3>{Vec3(NAN, 0, 0)}), InputError);
  EXPECT_EQ(positions_of(r.result()), before);  // nothing changed
  EXPECT_FALSE(r.focused());

  // Raise one interior D vertex: its faces' normals and areas follow, M follows through the
  // link, the maps around it are dropped.
  const int v = (kN / 2) * (kN + 1) + kN / 2;
  const Vec3 p = m.point(VertexHandle(v)) + Vec3(0, 0, 0.05);
  const double area_before = r.domain().area(r.domain().vertex_faces(v)[0]);
  const auto report = r.move_domain(std::vector<int>{v}, std::vector<Vec3>{p});
  EXPECT_EQ(report.moved_vertices, 1u);
  EXPECT_EQ(report.changed_faces, r.domain().vertex_faces(v).size());
  EXPECT_GT(report.dropped_maps, 0u);
  EXPECT_GT(report.rescaled_faces, 0u);
  EXPECT_EQ(report.remeasured_faces, 0u);                  // every covered area has its shares
  EXPECT_EQ(report.strained_faces, report.changed_faces);  // 0.05 up on a 1/30 grid: strained
  EXPECT_GT(r.domain().area(r.domain().vertex_faces(v)[0]), area_before);
  EXPECT_TRUE(r.focused());
  EXPECT_FALSE(report.changes.vertices_moved.empty());
  test::expect_link_valid(r, "after move_domain");
  const auto focus = r.focus_vertices();
  EXPECT_GT(focus.size(), 6u);
  EXPECT_LT(focus.size(), 100u);
  r.step();
  test::expect_link_valid(r, "after a focused step");
  r.reset_focus();
  EXPECT_EQ(r.focus_vertices().size(), r.num_vertices());
}

TEST(EditRemesh, Approach1FollowsADragOfManySmallEdits) {
  // The interactive loop: each new handle transform moves D and gets one step.
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  MultiresEdit edit(m, region);
  EditRemesher er(m, region, options_for(EditRemeshApproach::Approach1));
  for (int k = 1; k <= 8; ++k) er.update(edit.edit(lift(0.1 * k)), 1);
  for (int k = 0; k < 3; ++k) er.remesher().step();
  test::expect_link_valid(er.remesher(), "after the drag");
  const Mesh edited = with_positions(m, edit.edit(lift(0.8)));
  const QualityReport q = quality(edited, er.remesher().result(), 1.15 / kN);
  std::printf("approach 1, drag of 8 edits: min angle %.1f deg, %zu fold-overs\n",
              q.result.min_angle, q.fold_overs);
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_GE(q.result.min_angle, 20.0);
}

TEST(EditRemesh, ThePipelineRemeshesAsTheTwoPartsOneAfterTheOther) {
  // The edit of the next transform side by side with the remesh of this one (edit_pipeline.h):
  // every update's changes and the final M the same, bit for bit, as one part after the other.
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  std::vector<Eigen::Matrix4d> transforms;
  for (int k = 1; k <= 6; ++k) transforms.push_back(lift(0.1 * k));
  MultiresEdit serial_edit(m, region);
  EditRemesher serial(m, region, options_for(EditRemeshApproach::Approach1));
  std::vector<std::vector<int>> serial_moved;
  for (const auto& t : transforms) {
    const EditRemesher::Update u = serial.update(serial_edit.edit(t), 1);
    serial_moved.push_back(u.steps.front().vertices_moved);
  }
  MultiresEdit side_edit(m, region);
  EditRemesher side(m, region, options_for(EditRemeshApproach::Approach1));
  std::vector<std::vector<int>> side_moved;
  std::vector<std::size_t> order;
  run_edit_pipeline(
      transforms, [&](const Eigen::Matrix4d& t) { return side_edit.edit(t); }, side, 1,
      [&](std::size_t k, const EditRemesher::Update& u) {
        order.push_back(k);
        side_moved.push_back(u.steps.front().vertices_moved);
      });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(side_moved, serial_moved);
  const Mesh a = serial.remesher().result(), b = side.remesher().result();
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  EXPECT_EQ(positions_of(a), positions_of(b));
  EXPECT_GT(a.n_faces(), m.n_faces());  // the lifts did stretch the flank: real remeshing

  // An edit that fails reaches the caller, after the updates before it.
  std::size_t done = 0;
  EXPECT_THROW(run_edit_pipeline(
                   transforms,
                   [&](const Eigen::Matrix4d& t) {
                     if (t(2, 3) > 0.25) throw InputError("edit refused");
                     return side_edit.edit(t);
                   },
                   side, 1, [&](std::size_t, const EditRemesher::Update&) { ++done; }),
               InputError);
  EXPECT_EQ(done, 2u);
}

TEST(EditRemesh, Approach2KeepsMStillUntilTheEditWhileApproach1Reshapes) {
  // An irregular D, no edit, the region focused, DCM's band wide enough to leave every edge of
  // the jittered grid alone and no sliver mending: what remains is the relaxation. In the local
  // maps of approach 1 it reshapes the region; approach 2's region map is its equilibrium, so M
  // stays (up to the solver's rounding).
  const Mesh m = jittered_grid();
  const EditRegion region = central_region(m);
  std::vector<int> region_faces, inside_faces;
  for (auto f : m.faces()) {
    int in = 0;
    for (auto v : m.fv_range(f))
      in += std::find(region.roi.begin(), region.roi.end(), v.idx()) != region.roi.end();
    if (in > 0) region_faces.push_back(f.idx());
    if (in == 3) inside_faces.push_back(f.idx());
  }
  double moved[2] = {0, 0};
  for (int a = 0; a < 2; ++a) {
    RemeshParams params;
    params.targets = EdgeTargets::from_band(0.1 / kN, 5.0 / kN);
    params.sliver_angle = 0;
    params.region.faces = inside_faces;
    Remesher r(m, params);
    if (a == 1) r.use_region_parameterization(region_faces);
    r.focus_on(region_faces);
    for (int k = 0; k < 3; ++k) r.step();
    const Mesh out = r.result();
    ASSERT_EQ(out.n_vertices(), m.n_vertices());
    for (auto v : m.vertices()) moved[a] = std::max(moved[a], (out.point(v) - m.point(v)).norm());
  }
  std::printf(
      "no edit, region focused, 3 steps: largest move %.3g (approach 1), %.3g (approach 2)\n",
      moved[0], moved[1]);
  EXPECT_GT(moved[0], 0.05 / kN);
  EXPECT_LT(moved[1], 1e-9);
}

TEST(EditRemesh, Approach2AfterALargeLiftHasNoFoldOversAndStaysInTheRegion) {
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  MultiresEdit edit(m, region);
  const Mesh edited = with_positions(m, edit.edit(lift(0.8)));
  EditRemesher er(m, region, options_for(EditRemeshApproach::Approach2));
  er.update(positions_of(edited), 6);
  test::expect_link_valid(er.remesher(), "approach 2");
  const Mesh remeshed = er.remesher().result();
  const QualityReport q = quality(edited, remeshed, 1.15 / kN);
  std::size_t far = 0;
  const std::size_t far_changed =
      far_vertices_changed(er.remesher(), m, kRoiRadius + 1.5 / kN, far);
  std::printf(
      "approach 2, lift 0.8: min angle %.1f deg edited D, %.1f deg M; %zu fold-overs; "
      "%zu -> %zu faces; outside changed %zu of %zu\n",
      q.original.min_angle, q.result.min_angle, q.fold_overs, m.n_faces(), remeshed.n_faces(),
      far_changed, far);
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_GT(remeshed.n_faces(), m.n_faces());
  EXPECT_GT(q.result.min_angle, q.original.min_angle);
  EXPECT_EQ(far_changed, 0u);
}

TEST(EditRemesh, BadOptionsAreRefused) {
  const Mesh m = bumpy_grid();
  const EditRegion region = central_region(m);
  EditRemeshOptions o;
  EXPECT_THROW(EditRemesher(m, region, o), InputError);  // no target
  EditRemeshApproach a;
  EXPECT_THROW(parse_edit_remesh_approach("approach3", a), InputError);
  EXPECT_FALSE(parse_edit_remesh_approach("none", a));
  EditRemesher er(m, region, options_for(EditRemeshApproach::Approach1));
  EXPECT_THROW(er.update(std::vector<Vec3>(3)), InputError);
}

}  // namespace
}  // namespace dynremesh
