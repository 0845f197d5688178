#include "core/fairing_energy.h"

#include <algorithm>
#include <string>

#include "core/errors.h"

namespace dynremesh {

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

// cot of the angle at `apex` in the triangle (apex, u, w).
double cotangent(const Vec3& apex, const Vec3& u, const Vec3& w) {
  const Vec3 a = u - apex, b = w - apex;
  const double s = OpenMesh::cross(a, b).norm();
  return s > 0 ? OpenMesh::dot(a, b) / s : 0.0;
}

// Weight of the edge (v, neighbour of h): (cot alpha + cot beta) / 2 over its one or two
// faces, or 1 for uniform weights. Negative cotangent sums (two obtuse opposite angles) are
// clamped to zero: on scanned meshes with needles they would make the energy indefinite and the
// Cholesky factorization fail, and a zero weight only drops one edge from the stencil.
double edge_weight(const Mesh& m, HalfedgeHandle h, FairingWeights weights) {
  if (weights == FairingWeights::Uniform) return 1.0;
  double w = 0;
  for (HalfedgeHandle side : {h, m.opposite_halfedge_handle(h)}) {
    if (m.is_boundary(side)) continue;
    const VertexHandle apex = m.to_vertex_handle(m.next_halfedge_handle(side));
    w += 0.5 * cotangent(m.point(apex), m.point(m.from_vertex_handle(side)),
                         m.point(m.to_vertex_handle(side)));
  }
  return std::max(w, 0.0);
}

// The mass that turns the weighted sum into a Laplace-Beltrami estimate: a third of the
// one-ring area (cotangent) or the valence (uniform). Only the thin-plate energy needs it.
double vertex_mass(const Mesh& m, VertexHandle v, FairingWeights weights) {
  double mass = 0;
  if (weights == FairingWeights::Uniform) {
    for (auto it = m.cvv_begin(v); it.is_valid(); ++it) mass += 1;
    return std::max(mass, 1.0);
  }
  for (auto f = m.cvf_begin(v); f.is_valid(); ++f) {
    auto c = m.cfv_begin(*f);
    const Vec3 a = m.point(*c++), b = m.point(*c++), d = m.point(*c);
    mass += OpenMesh::cross(b - a, d - a).norm() / 6.0;
  }
  return mass > 0 ? mass : 1e-300;
}

// Local numbering: the rows first, then the vertices the energy reaches.
struct LocalIndex {
  std::vector<int>& local;   // per mesh vertex, -1 if not reached
  std::vector<int>& global;  // per local index
  int add(int v) {
    if (local[v] < 0) {
      local[v] = static_cast<int>(global.size());
      global.push_back(v);
    }
    return local[v];
  }
};

// Rows of the weighted Laplacian Lw for the first `rows` local vertices; neighbours get local
// indices on the way.
Sparse laplacian_rows(const Mesh& m, LocalIndex& index, int rows, FairingWeights weights) {
  std::vector<Triplet> t;
  for (int r = 0; r < rows; ++r) {
    const VertexHandle v(index.global[r]);
    double diagonal = 0;
    for (auto h = m.cvoh_begin(v); h.is_valid(); ++h) {
      const double w = edge_weight(m, *h, weights);
      t.emplace_back(r, index.add(m.to_vertex_handle(*h).idx()), w);
      diagonal -= w;
    }
    t.emplace_back(r, r, diagonal);
  }
  Sparse lw(rows, static_cast<int>(index.global.size()));
  lw.setFromTriplets(t.begin(), t.end());
  return lw;
}

}  // namespace

EnergyHessian::EnergyHessian(const Mesh& mesh, const std::vector<int>& rows, FairingEnergy energy,
                             FairingWeights weights)
    : rows_(rows), local_(mesh.n_vertices(), -1) {
  LocalIndex index{local_, columns_};
  for (int v : rows_) index.add(v);
  const int nr = static_cast<int>(rows_.size());
  if (static_cast<int>(columns_.size()) != nr) throw InputError("a free vertex is listed twice");
  if (energy == FairingEnergy::Membrane) {
    matrix_ = -laplacian_rows(mesh, index, nr, weights);
    return;
  }
  // Thin plate: Lw M^-1 Lw restricted to the rows. Lw is symmetric, so its rows' rows are the
  // transposed rows' columns of Lw over the rows and their one-ring.
  for (int r = 0; r < nr; ++r)
    for (auto w = mesh.cvv_begin(VertexHandle(rows_[r])); w.is_valid(); ++w) index.add(w->idx());
  const int nk = static_cast<int>(columns_.size());
  const Sparse lw = laplacian_rows(mesh, index, nk, weights);
  Eigen::VectorXd inverse_mass(nk);
  for (int k = 0; k < nk; ++k)
    inverse_mass[k] = 1.0 / vertex_mass(mesh, VertexHandle(columns_[k]), weights);
  const Sparse lw_rows = lw.leftCols(nr);
  matrix_ = Sparse(lw_rows.transpose()) * (inverse_mass.asDiagonal() * lw);
}

}  // namespace dynremesh
