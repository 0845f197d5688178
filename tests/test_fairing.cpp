// Freeform modeling by discrete fairing (thesis 4.4.1): region, handle, C1 boundary, and the
// factorization kept per region.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/fairing.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

constexpr int kN = 24;  // grid squares per side on [0, 1]^2

// Region: vertices within 0.4 of the centre; handle: within 0.1.
EditRegion disk_region(const Mesh& m, double roi_radius = 0.4, double handle_radius = 0.1) {
  EditRegion r;
  for (auto v : m.vertices()) {
    const Vec3 p = m.point(v);
    const double d = std::hypot(p[0] - 0.5, p[1] - 0.5);
    if (d <= roi_radius) r.roi.push_back(v.idx());
    if (d <= handle_radius) r.handle.push_back(v.idx());
  }
  return r;
}

Eigen::Matrix4d translation(double x, double y, double z) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t.block<3, 1>(0, 3) = Eigen::Vector3d(x, y, z);
  return t;
}

const FairingOptions kAllOptions[] = {
    {FairingEnergy::Membrane, FairingWeights::Cotangent},
    {FairingEnergy::ThinPlate, FairingWeights::Cotangent},
    {FairingEnergy::Membrane, FairingWeights::Uniform},
    {FairingEnergy::ThinPlate, FairingWeights::Uniform},
};

TEST(Fairing, IdentityTransformLeavesTheMeshUnchanged) {
  const Mesh m = test::grid(kN, 1.0, [](double x, double y) {
    return 0.05 * std::sin(9 * x) * std::cos(7 * y);  // not fair: the identity must still keep it
  });
  for (const FairingOptions& o : kAllOptions) {
    const FreeformEdit edit(m, disk_region(m), o);
    const std::vector<Vec3> p = edit.deform(Eigen::Matrix4d::Identity());
    for (auto v : m.vertices()) EXPECT_LE((p[v.idx()] - m.point(v)).norm(), 1e-9);
  }
}

TEST(Fairing, TranslatedHandleBendsTheRegionSmoothlyAndLeavesTheRestAlone) {
  const Mesh m = test::flat_grid(kN);
  const EditRegion region = disk_region(m);
  std::vector<char> in_roi(m.n_vertices(), 0);
  for (int v : region.roi) in_roi[v] = 1;
  const double lift = 0.2;
  for (const FairingOptions& o : kAllOptions) {
    const FreeformEdit edit(m, region, o);
    const std::vector<Vec3> p = edit.deform(translation(0, 0, lift));
    for (auto v : m.vertices()) {
      if (!in_roi[v.idx()]) {
        EXPECT_EQ(p[v.idx()], m.point(v)) << "outside vertex " << v.idx() << " moved";
      } else {
        // Only z moves on a flat grid lifted straight up.
        EXPECT_NEAR(p[v.idx()][0], m.point(v)[0], 1e-12);
        EXPECT_NEAR(p[v.idx()][1], m.point(v)[1], 1e-12);
      }
    }
    for (int h : region.handle) EXPECT_NEAR(p[h][2], lift, 1e-12);
    // Along the ray y = 0.5 from the handle's rim to the region's boundary the lift falls
    // strictly and stays between 0 and the handle's lift.
    double previous = lift;
    int samples = 0;
    for (int i = kN / 2 + 3; i <= kN; ++i) {
      const int v = (kN / 2) * (kN + 1) + i;
      if (!in_roi[v]) break;
      const double z = p[v][2];
      EXPECT_LT(z, previous) << "x = " << m.point(VertexHandle(v))[0];
      EXPECT_GT(z, 0.0);
      previous = z;
      ++samples;
    }
    EXPECT_GE(samples, 5);
  }
}

// The membrane minimiser has a vanishing cotangent Laplacian at every free vertex, checked with
// an umbrella written independently of the solver.
TEST(Fairing, MembraneSolutionIsDiscreteHarmonic) {
  const Mesh m = test::grid(kN, 1.0, [](double x, double y) { return 0.1 * x * x + 0.05 * y; });
  const EditRegion region = disk_region(m);
  const FreeformEdit edit(m, region, {FairingEnergy::Membrane, FairingWeights::Cotangent});
  const std::vector<Vec3> p = edit.fair(translation(0.02, -0.01, 0.15));
  std::vector<char> handle(m.n_vertices(), 0);
  for (int h : region.handle) handle[h] = 1;
  for (int v : region.roi) {
    if (handle[v]) continue;
    Vec3 umbrella(0, 0, 0);
    for (auto h = m.cvoh_begin(VertexHandle(v)); h.is_valid(); ++h) {
      double w = 0;
      for (auto side : {*h, m.opposite_halfedge_handle(*h)}) {
        const Vec3 a = m.point(m.from_vertex_handle(side)), b = m.point(m.to_vertex_handle(side));
        const Vec3 c = m.point(m.to_vertex_handle(m.next_halfedge_handle(side)));
        w += 0.5 * OpenMesh::dot(a - c, b - c) / OpenMesh::cross(a - c, b - c).norm();
      }
      umbrella += std::max(w, 0.0) * (p[m.to_vertex_handle(*h).idx()] - p[v]);
    }
    EXPECT_LT(umbrella.norm(), 1e-10) << "vertex " << v;
  }
}

TEST(Fairing, FactorizationReuseMatchesAFreshSolve) {
  const Mesh m = test::grid(kN, 1.0, [](double x, double y) { return 0.1 * std::sin(3 * x + y); });
  const EditRegion region = disk_region(m);
  Eigen::Matrix4d rotate = Eigen::Matrix4d::Identity();
  rotate.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized()).toRotationMatrix();
  rotate.block<3, 1>(0, 3) = Eigen::Vector3d(0.1, 0.0, 0.3);
  const Eigen::Matrix4d transforms[] = {translation(0, 0, 0.2), rotate, translation(0.1, 0, 0)};
  for (const FairingOptions& o : kAllOptions) {
    const FreeformEdit reused(m, region, o);
    for (const Eigen::Matrix4d& t : transforms) {
      const std::vector<Vec3> a = reused.deform(t);
      const std::vector<Vec3> b = FreeformEdit(m, region, o).deform(t);
      for (std::size_t v = 0; v < a.size(); ++v) EXPECT_LE((a[v] - b[v]).norm(), 1e-12);
    }
  }
}

TEST(Fairing, BadRegionsAreRefused) {
  const Mesh m = test::flat_grid(4);
  EXPECT_NE(test::error_of([&] {
              FreeformEdit(m, {{0, 1, 99}, {0}});
            }).find("out of range"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              FreeformEdit(m, {{0, 1}, {2}});
            }).find("not in the region"),
            std::string::npos);
  EXPECT_NE(test::error_of([&] {
              FreeformEdit(m, {{0, 1}, {}});
            }).find("handle is empty"),
            std::string::npos);
  // The whole mesh as region with the handle as the only anchor is fine ...
  std::vector<int> all;
  for (auto v : m.vertices()) all.push_back(v.idx());
  EXPECT_EQ(test::error_of([&] { FreeformEdit(m, {all, {0}}); }), "");
}

// Largest |a - b| over the free vertices, relative to the largest |a|.
double relative_difference(const std::vector<Vec3>& a, const std::vector<Vec3>& b,
                           const std::vector<int>& free_vertices) {
  double diff = 0, scale = 0;
  for (int v : free_vertices) {
    diff = std::max(diff, (a[v] - b[v]).norm());
    scale = std::max(scale, a[v].norm());
  }
  return diff / scale;
}

std::vector<int> free_of(const EditRegion& r) {
  std::vector<int> out;
  for (int v : r.roi)
    if (std::find(r.handle.begin(), r.handle.end(), v) == r.handle.end()) out.push_back(v);
  return out;
}

TEST(Fairing, CholmodAndSimplicialSolversGiveTheSamePositions) {
  if (!cholesky_solver_available(CholeskySolver::CholmodSupernodal))
    GTEST_SKIP() << "built without CHOLMOD";
  const Mesh m = test::grid(kN, 1.0, [](double x, double y) { return 0.1 * std::sin(3 * x + y); });
  const EditRegion region = disk_region(m);
  const std::vector<int> free_vertices = free_of(region);
  std::vector<Vec3> start(m.n_vertices());
  for (auto v : m.vertices()) start[v.idx()] = m.point(v);
  for (int h : region.handle) start[h] += Vec3(0.05, 0, 0.2);
  for (FairingOptions o : kAllOptions) {
    o.solver = CholeskySolver::SimplicialLDLT;
    const FairingSystem simplicial(m, free_vertices, o);
    o.solver = CholeskySolver::CholmodSupernodal;
    const FairingSystem supernodal(m, free_vertices, o);
    EXPECT_EQ(simplicial.solver(), CholeskySolver::SimplicialLDLT);
    EXPECT_EQ(supernodal.solver(), CholeskySolver::CholmodSupernodal);  // no fallback here
    std::vector<Vec3> a = start, b = start;
    simplicial.solve(a);
    supernodal.solve(b);
    EXPECT_LE(relative_difference(a, b, free_vertices), 1e-9);
    EXPECT_GT(relative_difference(a, start, free_vertices), 1e-3);  // the solve did something
  }
}

// A system cut from an energy assembled for more rows (a multi-band level: some region
// vertices held at their positions) is the one assembled for its free vertices alone.
TEST(Fairing, SystemCutFromASharedEnergyMatchesItsOwnAssembly) {
  const Mesh m = test::grid(kN, 1.0, [](double x, double y) { return 0.1 * std::cos(2 * x * y); });
  const EditRegion region = disk_region(m);
  const std::vector<int> rows = free_of(region);
  std::vector<int> released;  // every third row vertex stays where it is
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (k % 3 != 0) released.push_back(rows[k]);
  std::vector<Vec3> start(m.n_vertices());
  for (auto v : m.vertices()) start[v.idx()] = m.point(v);
  for (int h : region.handle) start[h] += Vec3(0, 0, 0.3);
  for (const FairingOptions& o : kAllOptions) {
    const EnergyHessian energy(m, rows, o.energy, o.weights);
    const FairingSystem cut(m, energy, released, o.solver);
    const FairingSystem own(m, released, o);
    std::vector<Vec3> a = start, b = start;
    cut.solve(a);
    own.solve(b);
    EXPECT_LE(relative_difference(a, b, released), 1e-12);
  }
  const EnergyHessian energy(m, released, FairingEnergy::ThinPlate, FairingWeights::Cotangent);
  EXPECT_NE(test::error_of([&] { FairingSystem(m, energy, rows); }).find("not in the energy"),
            std::string::npos);
}

}  // namespace
}  // namespace dynremesh
