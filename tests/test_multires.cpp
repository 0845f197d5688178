// Multiresolution modeling with multi-band Phong detail (thesis 4.4.2-4.4.4).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/fairing.h"
#include "core/multires.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

constexpr int kN = 64;
constexpr double kBumpHeight = 0.03, kBumpSigma = 0.03, kBumpRing = 0.25;
constexpr int kBumps = 8;

Vec3 bump_centre(int b) {
  const double a = 2 * M_PI * b / kBumps;
  return Vec3(0.5 + kBumpRing * std::cos(a), 0.5 + kBumpRing * std::sin(a), 0);
}

Mesh bumpy_plate() {
  return test::grid(kN, 1.0, [](double x, double y) {
    double z = 0;
    for (int b = 0; b < kBumps; ++b) {
      const Vec3 c = bump_centre(b);
      z += kBumpHeight * std::exp(-((x - c[0]) * (x - c[0]) + (y - c[1]) * (y - c[1])) /
                                  (2 * kBumpSigma * kBumpSigma));
    }
    return z;
  });
}

EditRegion disk_region(const Mesh& m, double roi_radius, double handle_radius) {
  EditRegion r;
  for (auto v : m.vertices()) {
    const double d = std::hypot(m.point(v)[0] - 0.5, m.point(v)[1] - 0.5);
    if (d <= roi_radius) r.roi.push_back(v.idx());
    if (d <= handle_radius) r.handle.push_back(v.idx());
  }
  return r;
}

int nearest_vertex(const Mesh& m, const Vec3& p) {
  int best = 0;
  for (auto v : m.vertices())
    if ((m.point(v) - p).sqrnorm() < (m.point(VertexHandle(best)) - p).sqrnorm()) best = v.idx();
  return best;
}

// h of `p` on the Phong field of `base` (vertex normals from `base`), searched from v's one-ring.
PhongCoord offset_on(const Domain& d, const std::vector<Vec3>& base, int v, const Vec3& p) {
  std::vector<Vec3> normals(base.size());
  std::vector<int> all(base.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  update_vertex_normals(d, base, all, normals);
  return locate_phong_base(d, base, normals, d.vertex_faces(v).front(), p);
}

Eigen::Matrix4d lift(double z) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(2, 3) = z;
  return t;
}

TEST(Multires, IdentityEditReproducesTheMesh) {
  const Mesh m = bumpy_plate();
  MultiresEdit edit(m, disk_region(m, 0.45, 0.08));
  const std::vector<Vec3>& p = edit.edit(Eigen::Matrix4d::Identity());
  double worst = 0;
  for (auto v : m.vertices()) worst = std::max(worst, (p[v.idx()] - m.point(v)).norm());
  EXPECT_LE(worst, 1e-9);
}

TEST(Multires, LevelsGetSmootherTowardsTheBase) {
  const Mesh m = bumpy_plate();
  const MultiresEdit edit(m, disk_region(m, 0.45, 0.08));
  ASSERT_EQ(edit.num_levels(), 5);
  const auto& kept = edit.stats().kept_per_level;
  for (int i = 1; i < 5; ++i) EXPECT_LT(kept[i - 1], kept[i]);
  // Mean squared umbrella over the free vertices: each level is rougher than the one below.
  double previous = -1;
  for (int i = 0; i < edit.num_levels(); ++i) {
    const auto& p = edit.level(i);
    double sum = 0;
    for (int v : edit.free_vertices()) {
      Vec3 u(0, 0, 0);
      int n = 0;
      for (auto w = m.cvv_begin(VertexHandle(v)); w.is_valid(); ++w, ++n) u += p[w->idx()];
      sum += (u / n - p[v]).sqrnorm();
    }
    EXPECT_GT(sum, previous) << "level " << i;
    previous = sum;
  }
}

// Lifting the handle bends the plate; each bump keeps its height over the bent smooth base
// (its Phong normal offset) within 1 %. Detail carried in global coordinates (FreeformEdit) does
// not: it stays vertical while the base tilts.
TEST(Multires, BumpsKeepTheirNormalOffsetsWhileThePlateBends) {
  const Mesh m = bumpy_plate();
  const EditRegion region = disk_region(m, 0.45, 0.08);
  MultiresEdit edit(m, region);
  const Eigen::Matrix4d t = lift(0.25);
  const std::vector<Vec3> result = edit.edit(t);
  const std::vector<Vec3> global = FreeformEdit(m, region).deform(t);
  const Domain& d = edit.topology();
  double worst = 0, worst_global = 0, min_tilt = 1e9;
  for (int b = 0; b < kBumps; ++b) {
    const int v = nearest_vertex(m, bump_centre(b));
    const double before = offset_on(d, edit.level(0), v, m.point(VertexHandle(v))).h;
    const double after = offset_on(d, edit.edited_level(0), v, result[v]).h;
    const double after_global = offset_on(d, edit.edited_level(0), v, global[v]).h;
    worst = std::max(worst, std::abs(after - before) / before);
    worst_global = std::max(worst_global, std::abs(after_global - before) / before);
    // How far the base bent under the bump: the angle of its normal to the original's.
    std::vector<Vec3> n0(m.n_vertices()), n1(m.n_vertices());
    update_vertex_normals(d, edit.level(0), {v}, n0);
    update_vertex_normals(d, edit.edited_level(0), {v}, n1);
    min_tilt = std::min(min_tilt, std::acos(std::min(1.0, OpenMesh::dot(n0[v], n1[v]))));
    EXPECT_GT(result[v][2] - m.point(VertexHandle(v))[2], 0.05) << "bump " << b << " not lifted";
  }
  std::printf(
      "bump normal offsets: worst change %.3f %% (multi-band Phong), %.3f %% (global "
      "detail); base tilt under the bumps >= %.1f deg\n",
      100 * worst, 100 * worst_global, min_tilt * 180 / M_PI);
  EXPECT_GT(min_tilt * 180 / M_PI, 10.0);  // the plate really bends there
  EXPECT_LE(worst, 0.01);
  EXPECT_GT(worst_global, 3 * worst);
}

TEST(Multires, SolversGiveTheSameLevels) {
  if (!cholesky_solver_available(CholeskySolver::CholmodSupernodal))
    GTEST_SKIP() << "built without CHOLMOD";
  const Mesh m = bumpy_plate();
  const EditRegion region = disk_region(m, 0.45, 0.08);
  MultiresOptions o;
  o.base.solver = CholeskySolver::SimplicialLDLT;
  MultiresEdit simplicial(m, region, o);
  o.base.solver = CholeskySolver::CholmodSupernodal;
  MultiresEdit supernodal(m, region, o);
  const std::vector<Vec3> a = simplicial.edit(lift(0.2));
  const std::vector<Vec3> b = supernodal.edit(lift(0.2));
  for (int i = 0; i <= simplicial.num_levels(); ++i) {
    const std::vector<Vec3>& p = i < simplicial.num_levels() ? simplicial.level(i) : a;
    const std::vector<Vec3>& q = i < simplicial.num_levels() ? supernodal.level(i) : b;
    double diff = 0, scale = 0;
    for (int v : simplicial.free_vertices()) {
      diff = std::max(diff, (p[v] - q[v]).norm());
      scale = std::max(scale, p[v].norm());
    }
    EXPECT_LE(diff / scale, 1e-9) << (i < simplicial.num_levels() ? "level " : "edit ") << i;
  }
}

}  // namespace
}  // namespace dynremesh
