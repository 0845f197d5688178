// D moved under a kept M (Remesher::move_domain, thesis 4.4.5 approach 1): cached local maps are
// kept while their faces' strain is within LocalParamOptions::keep_strain, covered areas follow
// D's areas through their shares, and only faces strained beyond RemeshParams::focus_strain
// since they were last focused are remeshed.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <optional>

#include "core/quality.h"
#include "core/remesher.h"
#include "tests/remesh_checks.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

constexpr int kN = 24;

Mesh bumpy() {
  return test::grid(kN, 1.0,
                    [](double x, double y) { return 0.02 * std::sin(9 * x) * std::sin(7 * y); });
}

RemeshParams params(double keep_strain = LocalParamOptions{}.keep_strain,
                    std::optional<double> focus_strain = std::nullopt) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(1.3 / kN);
  p.local_param.keep_strain = keep_strain;
  p.focus_strain = focus_strain;
  return p;
}

// Moves every D vertex of r to f(its position).
Remesher::DomainMoveReport move_all(Remesher& r, const std::function<Vec3(const Vec3&)>& f) {
  std::vector<int> ids;
  std::vector<Vec3> to;
  for (auto v : r.domain().mesh().vertices()) {
    ids.push_back(v.idx());
    to.push_back(f(r.domain().mesh().point(v)));
  }
  return r.move_domain(ids, to);
}

// A rotation about an oblique axis and a translation.
Vec3 rigid(const Vec3& p) {
  const Eigen::Matrix3d rot =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Vector3d q = rot * Eigen::Vector3d(p[0], p[1], p[2]) + Eigen::Vector3d(0.3, -2, 5);
  return Vec3(q[0], q[1], q[2]);
}

TEST(DomainMove, RigidMotionKeepsEveryMapAndMFollowsWithNothingToRemesh) {
  Remesher r(bumpy(), params());
  for (int k = 0; k < 3; ++k) r.step();  // M differs from D, the cache holds maps
  std::vector<Vec3> before;
  for (auto v : r.mesh().vertices()) before.push_back(r.mesh().point(v));
  std::vector<double> areas;
  for (auto f : r.mesh().faces()) areas.push_back(r.context().coverage.coverage(f).area);

  const auto report = move_all(r, rigid);
  EXPECT_EQ(report.changed_faces, std::size_t(r.domain().num_faces()));
  EXPECT_GT(report.kept_maps, 100u);
  EXPECT_EQ(report.dropped_maps, 0u);
  EXPECT_EQ(report.strained_faces, 0u);
  EXPECT_GT(report.rescaled_faces, 0u);
  EXPECT_EQ(report.remeasured_faces, 0u);
  EXPECT_TRUE(r.focus_vertices().empty());
  test::expect_link_valid(r, "after the rigid move");

  // M moved rigidly with D; its covered areas are D's rigidly moved areas (rounding only).
  double worst_point = 0, worst_area = 0;
  std::size_t i = 0;
  for (auto v : r.mesh().vertices())
    worst_point = std::max(worst_point, (r.mesh().point(v) - rigid(before[i++])).norm());
  i = 0;
  for (auto f : r.mesh().faces()) {
    const double was = areas[i++], now = r.context().coverage.coverage(f).area;
    worst_area = std::max(worst_area, std::abs(now - was) / std::max(was, 1e-300));
  }
  EXPECT_LT(worst_point, 1e-12);
  EXPECT_LT(worst_area, 1e-12);
  const ChangeSet cs = r.step();
  EXPECT_TRUE(cs.vertices_moved.empty() && cs.faces_added.empty() && cs.faces_removed.empty());

  // With the tolerances off the same motion drops every map over a moved face and focuses all.
  Remesher legacy(bumpy(), params(-1, -1));
  for (int k = 0; k < 3; ++k) legacy.step();
  const auto off = move_all(legacy, rigid);
  EXPECT_EQ(off.kept_maps, 0u);
  EXPECT_EQ(off.dropped_maps, report.kept_maps);
  EXPECT_EQ(off.strained_faces, off.changed_faces);
  EXPECT_EQ(legacy.focus_vertices().size(), legacy.num_vertices());

  // A full step in the kept maps and one in maps rebuilt on the moved D give M of the same
  // quality (the maps differ by a rotation of the plane and by the faces a rebuild chooses).
  r.reset_focus();
  legacy.reset_focus();
  r.step();
  legacy.step();
  Mesh moved = bumpy();
  for (auto v : moved.vertices()) moved.set_point(v, rigid(moved.point(v)));
  const QualityReport qk = quality(moved, r.result(), 1.3 / kN);
  const QualityReport ql = quality(moved, legacy.result(), 1.3 / kN);
  std::printf(
      "rigid move + full step: min angle %.2f (kept maps) / %.2f (rebuilt), mean Q %.4f / "
      "%.4f, faces %zu / %zu\n",
      qk.result.min_angle, ql.result.min_angle, qk.result.mean_triangle_quality,
      ql.result.mean_triangle_quality, r.num_faces(), legacy.num_faces());
  EXPECT_EQ(qk.fold_overs, 0u);
  EXPECT_NEAR(qk.result.min_angle, ql.result.min_angle, 2.0);
  EXPECT_NEAR(qk.result.mean_triangle_quality, ql.result.mean_triangle_quality, 0.01);
}

TEST(DomainMove, UniformScaleRescalesCoveredAreasExactly) {
  // Every D area grows by s^2, so every covered area must too, merged sets included.
  Remesher r(bumpy(), params());
  for (int k = 0; k < 3; ++k) r.step();
  std::vector<double> areas;
  for (auto f : r.mesh().faces()) areas.push_back(r.context().coverage.coverage(f).area);
  const double s = 1.5;
  const auto report = move_all(r, [s](const Vec3& p) { return p * s; });
  EXPECT_EQ(report.remeasured_faces, 0u);
  EXPECT_EQ(report.kept_maps, 0u);  // a similarity strains every edge by 0.5: far beyond
  EXPECT_GT(report.dropped_maps, 100u);
  std::size_t i = 0, bad = 0, checked = 0;
  for (auto f : r.mesh().faces()) {
    const Coverage& c = r.context().coverage.coverage(f);
    const double want = areas[i++] * s * s;
    if (c.faces.empty()) continue;  // no map measured it (M's own area): not D's to follow
    ++checked;
    if (std::abs(c.area - want) > 1e-12 * want) ++bad;
  }
  EXPECT_GT(checked, r.num_faces() / 2);
  EXPECT_EQ(bad, 0u);
}

TEST(DomainMove, StrongStretchRebuildsMapsAndRemeshesWell) {
  const Mesh m = bumpy();
  Remesher r(m, params());
  for (int k = 0; k < 3; ++k) r.step();
  auto stretch = [](const Vec3& p) { return Vec3(p[0] * (1 + 0.6 * p[0]), p[1], p[2]); };
  const auto report = move_all(r, stretch);
  EXPECT_GT(report.dropped_maps, 100u);
  EXPECT_GT(report.strained_faces, report.changed_faces / 2);
  for (int k = 0; k < 6; ++k) r.step();
  test::expect_link_valid(r, "after the stretch");
  test::expect_manifold(r.mesh(), "after the stretch");
  Mesh stretched = m;
  for (auto v : stretched.vertices()) stretched.set_point(v, stretch(stretched.point(v)));
  const QualityReport q = quality(stretched, r.result(), 1.3 / kN);
  std::printf("stretch + 6 steps: min angle %.1f deg, %zu fold-overs\n", q.result.min_angle,
              q.fold_overs);
  EXPECT_EQ(q.fold_overs, 0u);
  EXPECT_GE(q.result.min_angle, 20.0);
}

TEST(DomainMove, SmallStrainsAddUpUntilMapsAreRebuiltAndFacesFocused) {
  // 0.8 % more in x per move, no steps in between: with a focus tolerance of 2 % the focus takes
  // the faces whenever 2 % have gathered since they were last focused (moves 3 and 6: 1.008^3 =
  // 1.024); the maps built before the first move are kept until 5 % (1.008^6 = 1.049 kept,
  // 1.008^7 = 1.057 dropped).
  Remesher r(bumpy(), params(LocalParamOptions{}.keep_strain, 0.02));
  r.step();
  for (int k = 1; k <= 7; ++k) {
    const auto report = move_all(r, [](const Vec3& p) { return Vec3(p[0] * 1.008, p[1], p[2]); });
    const bool focus = k == 3 || k == 6;
    EXPECT_EQ(report.strained_faces, focus ? report.changed_faces : 0u) << "move " << k;
    if (k < 7) {
      EXPECT_EQ(report.dropped_maps, 0u) << "move " << k;
      EXPECT_GT(report.kept_maps, 100u) << "move " << k;
    } else {
      EXPECT_EQ(report.kept_maps, 0u);
      EXPECT_GT(report.dropped_maps, 100u);
    }
  }
}

TEST(DomainMove, ByDefaultFacesAreFocusedWhenTheMapsOverThemAreRebuilt) {
  // The default focus tolerance is the maps' (remesh_params.h), whatever they are set to: the
  // same 0.8 % steps focus no face while the maps are kept (moves 1-6) and every face at the
  // move that drops them (7).
  EXPECT_EQ(RemeshParams{}.focus_tolerance(), LocalParamOptions{}.keep_strain);
  EXPECT_EQ(params(0.08).focus_tolerance(), 0.08);
  EXPECT_EQ(params(0.08, 0.02).focus_tolerance(), 0.02);
  Remesher r(bumpy(), params());
  r.step();
  for (int k = 1; k <= 7; ++k) {
    const auto report = move_all(r, [](const Vec3& p) { return Vec3(p[0] * 1.008, p[1], p[2]); });
    EXPECT_EQ(report.strained_faces, k == 7 ? report.changed_faces : 0u) << "move " << k;
    EXPECT_EQ(report.dropped_maps > 0, k == 7) << "move " << k;
  }
}

TEST(DomainMove, MapsBuiltAfterAMoveMeasureStrainFromTheirOwnBuild) {
  // Maps built on D as loaded read their reference lengths from D (they keep none); maps built
  // after D moved keep their own. A 6 % stretch drops every map, the step after it builds new ones
  // on the stretched D, and 3 % more strains those by 3 % (kept), not by the 9.2 % since D was
  // loaded (which would drop them).
  Remesher r(bumpy(), params());
  r.step();
  const auto first = move_all(r, [](const Vec3& p) { return Vec3(p[0] * 1.06, p[1], p[2]); });
  EXPECT_EQ(first.kept_maps, 0u);
  EXPECT_GT(first.dropped_maps, 100u);
  r.step();
  const auto second = move_all(r, [](const Vec3& p) { return Vec3(p[0] * 1.03, p[1], p[2]); });
  EXPECT_EQ(second.dropped_maps, 0u);
  EXPECT_GT(second.kept_maps, 100u);
  // And 3 % more again: 6.1 % since those maps were built, beyond the 5 % kept.
  const auto third = move_all(r, [](const Vec3& p) { return Vec3(p[0] * 1.03, p[1], p[2]); });
  EXPECT_EQ(third.kept_maps, 0u);
  EXPECT_GT(third.dropped_maps, 100u);
}

TEST(DomainMove, EveryMapIsJudgedAsFaceByFace) {
  // The cache judges most maps by the D patches they touch and a bound on their strain headroom
  // (LocalParamCache::domain_moved); the verdicts must be those of testing each map's moved
  // faces. Likewise the covered areas found stale must be those over a moved face. A drag of
  // part of D (patches moved in part), strains growing unevenly so that maps cross the tolerance
  // at different moves, steps in between building new maps.
  Remesher r(bumpy(), params());
  r.step();
  const Mesh& dm = r.domain().mesh();
  std::vector<int> ids;
  for (auto v : dm.vertices())
    if (dm.point(v)[0] < 0.55) ids.push_back(v.idx());
  const double tolerance = LocalParamOptions{}.keep_strain;
  std::size_t kept = 0, dropped = 0;
  for (int k = 1; k <= 12; ++k) {
    std::vector<LocalParamPtr> before(r.mesh().n_vertices());
    for (auto v : r.mesh().vertices()) before[v.idx()] = r.context().cache.cached(v);
    std::vector<Vec3> to;
    for (int v : ids) {
      const Vec3 p = dm.point(VertexHandle(v));
      to.push_back(Vec3(p[0] * (1 + 0.004 * (1 + p[1])), p[1], p[2] + 0.002 * p[0]));
    }
    std::vector<char> moved(r.domain().num_faces(), 0);
    for (int v : ids)
      for (int f : r.domain().vertex_faces(v)) moved[f] = 1;
    // The M faces whose covered areas are stale (CoverageStore::domain_moved, which also skips
    // what it read at the last move of the same faces).
    std::size_t over_moved = 0;
    for (auto f : r.mesh().faces()) {
      const auto& covered = r.context().coverage.coverage(f).faces;
      over_moved += std::any_of(covered.begin(), covered.end(), [&](int g) { return moved[g]; });
    }
    const auto report = r.move_domain(ids, to);
    EXPECT_EQ(report.rescaled_faces + report.remeasured_faces, over_moved) << "move " << k;
    std::size_t kept_expected = 0, dropped_expected = 0;
    for (auto v : r.mesh().vertices()) {
      const LocalParamPtr& map = before[v.idx()];
      if (!map) continue;
      bool holds = false, fits = true;
      for (int i = 0; i < map->num_faces(); ++i) {
        const int f = map->domain_face(i);
        if (!moved[f]) continue;
        holds = true;
        fits = fits && strain_within(r.domain().squared_edge_lengths(f),
                                     map->built_lengths(r.domain(), i), tolerance);
      }
      kept_expected += holds && fits;
      dropped_expected += holds && !fits;
      EXPECT_EQ(r.context().cache.cached(v), fits ? map : nullptr)
          << "move " << k << ", vertex " << v.idx();
    }
    EXPECT_EQ(report.kept_maps, kept_expected) << "move " << k;
    EXPECT_EQ(report.dropped_maps, dropped_expected) << "move " << k;
    kept += kept_expected;
    dropped += dropped_expected;
    if (k % 3 == 0) r.step();
  }
  EXPECT_GT(kept, 1000u);
  EXPECT_GT(dropped, 100u);
}

}  // namespace
}  // namespace dynremesh
