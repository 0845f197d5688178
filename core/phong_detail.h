#pragma once
// Detail on a Phong-type normal field (thesis 4.4.3, Appendix B). A point p is written relative
// to a triangle (a, b, c) with vertex normals (Na, Nb, Nc) as
//     p = q + h N(q),  q = alpha a + beta b + gamma c,  N(q) = alpha Na + beta Nb + gamma Nc,
// gamma = 1 - alpha - beta, with the blended normal left unnormalised as in (B.1). Because the
// blended field is continuous across triangles, every point near the surface has a base point
// with non-negative barycentric coordinates in some triangle, which piecewise-constant normals
// cannot guarantee (Fig. 4.7).
#include <array>
#include <vector>

#include "core/domain.h"
#include "core/mesh.h"

namespace dynremesh {

struct PhongTriangle {
  std::array<Vec3, 3> p;  // a, b, c
  std::array<Vec3, 3> n;  // Na, Nb, Nc
};

struct PhongSolveOptions {
  int max_iterations = 7;    // the thesis: "5-7 iterations"
  double tolerance = 1e-12;  // on the Newton step (alpha, beta are dimensionless)
};

struct PhongBase {
  double alpha = 1.0 / 3, beta = 1.0 / 3, h = 0;
  int iterations = 0;
  bool converged = false;
  double gamma() const { return 1.0 - alpha - beta; }
  double min_coordinate() const;
};

// Newton's method on F(u, v) = (p - q(u, v)) x N(u, v) = 0 in the least-squares form (B.2),
// the 2x2 system solved by Cramer's rule, started at the barycentre. The Jacobian is taken at the
// current iterate (the thesis prints it at the origin, its Taylor expansion point); h is then
// the component of p - q along N(q), divided by |N(q)|^2 so that p = q + h N(q) holds exactly.
PhongBase solve_phong_base(const PhongTriangle& t, const Vec3& p,
                           const PhongSolveOptions& options = {});

// q + h N(q) for the given coordinates.
Vec3 phong_point(const PhongTriangle& t, double alpha, double beta, double h);

// A point encoded on a mesh: its base triangle (a face of the Domain) and (alpha, beta, h) on the
// face's corners in Domain::corners order.
struct PhongCoord {
  int face = -1;
  double alpha = 0, beta = 0, h = 0;
};

PhongTriangle phong_triangle(const Domain& topology, const std::vector<Vec3>& positions,
                             const std::vector<Vec3>& normals, int face);

// Finds the base point of p on the mesh (topology from `topology`, geometry from `positions` and
// `normals`, one per vertex): solves in `start_face` and, while a barycentric coordinate is
// negative, continues in the neighbour across the edge opposite the most negative one (B, side
// remark). Stops at a boundary or a face already visited and then keeps the solution whose
// smallest coordinate is largest: a slightly negative coordinate still reconstructs p exactly.
PhongCoord locate_phong_base(const Domain& topology, const std::vector<Vec3>& positions,
                             const std::vector<Vec3>& normals, int start_face, const Vec3& p);

Vec3 reconstruct(const Domain& topology, const std::vector<Vec3>& positions,
                 const std::vector<Vec3>& normals, const PhongCoord& c);

// Unit area-weighted vertex normals of `vertices` from `positions` (faces from `topology`),
// written into `normals` (which holds one entry per vertex).
void update_vertex_normals(const Domain& topology, const std::vector<Vec3>& positions,
                           const std::vector<int>& vertices, std::vector<Vec3>& normals);

}  // namespace dynremesh
