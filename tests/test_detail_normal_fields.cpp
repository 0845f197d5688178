// Fig. 4.7/4.8 of the thesis: detail encoded on a piecewise-constant normal field (face normals,
// the base point a projection onto a face's plane, negative barycentrics allowed: a "virtual"
// base point) reconstructs with artifacts after the base is edited, detail on the Phong normal
// field (phong_detail.h) does not. The piecewise-constant encoding lives here, as the
// comparison only.
//
// Set-up with a known expected surface: the base S0 is a smooth bump, the detailed surface S1
// its offset by h along the vertex normals (pure normal detail). Editing S0 into S0' (a single
// vertex pushed up, the displacement faired with the membrane energy, as in Fig. 4.8), the
// expected result is the offset of S0' at h: every reconstructed vertex at distance h from S0'.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/aabb_tree.h"
#include "core/domain.h"
#include "core/fairing.h"
#include "core/geometry.h"
#include "core/phong_detail.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

constexpr int kN = 24;

// Detail on face normals: base point q is p projected onto the plane of a face around the
// vertex, with barycentrics of any sign; p = q + h n_face.
struct ConstantNormalCoord {
  int face = -1;
  Vec3 bary;
  double h = 0;
};

Vec3 barycentric_in_plane(const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = OpenMesh::cross(b - a, c - a);
  const double area = n.sqrnorm();
  const double u = OpenMesh::dot(OpenMesh::cross(c - b, q - b), n) / area;
  const double v = OpenMesh::dot(OpenMesh::cross(a - c, q - c), n) / area;
  return Vec3(u, v, 1 - u - v);
}

// Among the faces around the vertex, the one whose projection is "most inside" (largest smallest
// coordinate): the natural choice when no prism holds the point.
ConstantNormalCoord encode_constant(const Domain& d, const std::vector<Vec3>& base, int vertex,
                                    const Vec3& p) {
  ConstantNormalCoord best;
  double best_min = -1e300;
  for (int f : d.vertex_faces(vertex)) {
    const auto& c = d.corners(f);
    const Vec3 &a = base[c[0]], &b = base[c[1]], &e = base[c[2]];
    Vec3 n = OpenMesh::cross(b - a, e - a);
    n /= n.norm();
    const double h = OpenMesh::dot(p - a, n);
    const Vec3 bary = barycentric_in_plane(p - h * n, a, b, e);
    const double m = std::min({bary[0], bary[1], bary[2]});
    if (m > best_min) best_min = m, best = {f, bary, h};
  }
  return best;
}

Vec3 reconstruct_constant(const Domain& d, const std::vector<Vec3>& base,
                          const ConstantNormalCoord& c) {
  const auto& k = d.corners(c.face);
  const Vec3 &a = base[k[0]], &b = base[k[1]], &e = base[k[2]];
  Vec3 n = OpenMesh::cross(b - a, e - a);
  n /= n.norm();
  return a * c.bary[0] + b * c.bary[1] + e * c.bary[2] + c.h * n;
}

std::vector<Vec3> vertex_normals(const Domain& d, const std::vector<Vec3>& p) {
  std::vector<Vec3> n(p.size(), Vec3(0, 0, 0));
  std::vector<int> all(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) all[i] = int(i);
  update_vertex_normals(d, p, all, n);
  return n;
}

Mesh with_positions(Mesh m, const std::vector<Vec3>& p) {
  for (auto v : m.vertices()) m.set_point(v, p[v.idx()]);
  return m;
}

struct Deviation {
  double mean = 0, max = 0;  // of | distance to S0' - h |, over the free vertices
  int folded = 0;            // reconstructed faces opposing the edited base's face
};

Deviation measure(const Domain& d, const Mesh& base_edited, const std::vector<Vec3>& result,
                  const std::vector<int>& measured, double h) {
  Deviation dev;
  const AabbTree tree(base_edited);
  for (int v : measured) {
    const double e = std::abs(std::sqrt(tree.closest_point(result[v]).sqr_distance) - h);
    dev.mean += e / measured.size();
    dev.max = std::max(dev.max, e);
  }
  for (int f = 0; f < d.num_faces(); ++f) {
    const auto& c = d.corners(f);
    const Vec3 n = OpenMesh::cross(result[c[1]] - result[c[0]], result[c[2]] - result[c[0]]);
    const Vec3& a = base_edited.point(VertexHandle(c[0]));
    const Vec3 nb = OpenMesh::cross(base_edited.point(VertexHandle(c[1])) - a,
                                    base_edited.point(VertexHandle(c[2])) - a);
    if (OpenMesh::dot(n, nb) <= 0) ++dev.folded;
  }
  return dev;
}

TEST(DetailNormalFields, PiecewiseConstantNormalsShowFig48ArtifactsThatPhongAvoids) {
  const Mesh s0 = test::grid(kN, 1.0, [](double x, double y) {
    return 0.25 * std::exp(-((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5)) / 0.03);
  });
  const Domain d(s0);
  std::vector<Vec3> base;
  for (auto v : s0.vertices()) base.push_back(s0.point(v));
  const double h = 1.0 / kN;  // the detail: one edge length along the normal
  const std::vector<Vec3> n0 = vertex_normals(d, base);
  std::vector<Vec3> detailed(base.size());
  for (std::size_t i = 0; i < base.size(); ++i) detailed[i] = base[i] + h * n0[i];

  // The edit (Fig. 4.8): the centre vertex pushed, the displacement faired by the membrane
  // energy over a disk around it.
  EditRegion region;
  int centre = -1;
  for (auto v : s0.vertices()) {
    const double r = std::hypot(base[v.idx()][0] - 0.5, base[v.idx()][1] - 0.5);
    if (r < 0.42) region.roi.push_back(v.idx());
    if (r < 1e-9) centre = v.idx();
  }
  ASSERT_GE(centre, 0);
  region.handle = {centre};
  FairingOptions membrane;
  membrane.energy = FairingEnergy::Membrane;
  FreeformEdit push(s0, region, membrane);
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  t(2, 3) = 0.3;
  const std::vector<Vec3> edited = push.deform(t);
  const std::vector<Vec3> n1 = vertex_normals(d, edited);

  // Encode every region vertex of S1 on S0 both ways, reconstruct both on S0'. Outside the
  // region S0 does not move, so both reconstruct the original there.
  std::vector<Vec3> phong = detailed, constant = detailed;
  int virtual_bases = 0, phong_outside = 0;
  for (int v : region.roi) {
    const ConstantNormalCoord cc = encode_constant(d, base, v, detailed[v]);
    virtual_bases += std::min({cc.bary[0], cc.bary[1], cc.bary[2]}) < -1e-9;
    constant[v] = reconstruct_constant(d, edited, cc);
    const PhongCoord pc = locate_phong_base(d, base, n0, d.vertex_faces(v)[0], detailed[v]);
    phong_outside += std::min({pc.alpha, pc.beta, 1 - pc.alpha - pc.beta}) < -1e-6;
    phong[v] = reconstruct(d, edited, n1, pc);
    // Both encodings reproduce the unedited surface exactly.
    ASSERT_LT((reconstruct_constant(d, base, cc) - detailed[v]).norm(), 1e-9);
    ASSERT_LT((reconstruct(d, base, n0, pc) - detailed[v]).norm(), 1e-9);
  }
  const Mesh base_edited = with_positions(s0, edited);
  const Deviation dc = measure(d, base_edited, constant, region.roi, h);
  const Deviation dp = measure(d, base_edited, phong, region.roi, h);
  std::printf(
      "Fig. 4.8 set-up (%zu region vertices, h = %.3g): piecewise-constant normals: %d virtual "
      "base points, offset error mean %.3g max %.3g (x h: %.2f), %d folded faces; Phong: %d "
      "base points outside, mean %.3g max %.3g (x h: %.2f), %d folded faces\n",
      region.roi.size(), h, virtual_bases, dc.mean, dc.max, dc.max / h, dc.folded, phong_outside,
      dp.mean, dp.max, dp.max / h, dp.folded);
  EXPECT_GT(virtual_bases, 0);  // the prisms of a curved base leave gaps (Fig. 4.7)
  EXPECT_EQ(phong_outside, 0);  // the continuous field always has a proper base point
  // The artifacts: reconstructed points off the expected offset surface, worst where the virtual
  // base points were extrapolated (measured: 0.5 h against 0.01 h). Folded faces are counted and
  // printed; this push does not fold any with either field.
  EXPECT_EQ(dp.folded, 0);
  EXPECT_GT(dc.max, 10 * dp.max);
  EXPECT_GT(dc.max, 0.25 * h);
  EXPECT_GT(dc.mean, 2 * dp.mean);
}

}  // namespace
}  // namespace dynremesh
