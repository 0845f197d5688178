#include "core/fairing.h"

#include <algorithm>
#include <cmath>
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

// Local numbering: free vertices first (0..nF-1), then the vertices the energy reaches.
struct LocalIndex {
  std::vector<int> local;   // per mesh vertex, -1 if not reached
  std::vector<int> global;  // per local index
  int add(int v) {
    if (local[v] < 0) {
      local[v] = static_cast<int>(global.size());
      global.push_back(v);
    }
    return local[v];
  }
};

// Rows of the weighted Laplacian Lw (Lw_ii = -sum w_ij) for the first `rows` local vertices;
// neighbours get local indices on the way.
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

// Every connected part of the free vertices must touch a held vertex, or the energy has a
// null space (the part could float freely) and the system is singular.
void check_anchored(const Mesh& m, const std::vector<int>& free_vertices,
                    const std::vector<int>& local) {
  const int n = static_cast<int>(free_vertices.size());
  std::vector<char> seen(n, 0);
  std::vector<int> stack;
  for (int s = 0; s < n; ++s) {
    if (seen[s]) continue;
    bool anchored = false;
    seen[s] = 1;
    stack.assign(1, s);
    while (!stack.empty()) {
      const VertexHandle v(free_vertices[stack.back()]);
      stack.pop_back();
      for (auto w = m.cvv_begin(v); w.is_valid(); ++w) {
        const int l = local[w->idx()];
        if (l < 0 || l >= n) {
          anchored = true;
        } else if (!seen[l]) {
          seen[l] = 1;
          stack.push_back(l);
        }
      }
    }
    if (!anchored)
      throw InputError("the free part of the region around vertex " +
                       std::to_string(free_vertices[s]) +
                       " touches no held vertex (add a handle or leave mesh outside the region)");
  }
}

}  // namespace

void validate_region(const Mesh& mesh, const EditRegion& region) {
  const int n = static_cast<int>(mesh.n_vertices());
  auto check = [&](const std::vector<int>& list, const char* what) {
    for (std::size_t i = 0; i < list.size(); ++i)
      if (list[i] < 0 || list[i] >= n)
        throw InputError(std::string(what) + " entry " + std::to_string(i) + ": vertex " +
                         std::to_string(list[i]) + " is out of range (the mesh has " +
                         std::to_string(n) + " vertices)");
  };
  check(region.roi, "region");
  check(region.handle, "handle");
  if (region.roi.empty()) throw InputError("the region of influence is empty");
  if (region.handle.empty()) throw InputError("the handle is empty");
  std::vector<char> in_roi(n, 0), in_handle(n, 0);
  for (int v : region.roi) in_roi[v] = 1;
  for (std::size_t i = 0; i < region.handle.size(); ++i) {
    if (!in_roi[region.handle[i]])
      throw InputError("handle entry " + std::to_string(i) + ": vertex " +
                       std::to_string(region.handle[i]) + " is not in the region");
    in_handle[region.handle[i]] = 1;
  }
  const bool any_free =
      std::any_of(region.roi.begin(), region.roi.end(), [&](int v) { return !in_handle[v]; });
  if (!any_free) throw InputError("every region vertex is in the handle: nothing to fair");
}

FairingSystem::FairingSystem(const Mesh& mesh, const std::vector<int>& free_vertices,
                             FairingOptions options)
    : free_(free_vertices) {
  LocalIndex index{std::vector<int>(mesh.n_vertices(), -1), {}};
  for (int v : free_) index.add(v);
  const int nf = static_cast<int>(free_.size());
  if (static_cast<int>(index.global.size()) != nf)
    throw InputError("a free vertex is listed twice");
  check_anchored(mesh, free_, index.local);

  Sparse a;  // free rows x (free, held) columns of the symmetric energy Hessian
  if (options.energy == FairingEnergy::Membrane) {
    a = -laplacian_rows(mesh, index, nf, options.weights);
  } else {
    // Thin plate: Lw M^-1 Lw restricted to the free rows. Lw is symmetric, so its free rows are
    // the transposed free columns of the rows over free vertices and their one-ring.
    for (int r = 0; r < nf; ++r)
      for (auto w = mesh.cvv_begin(VertexHandle(free_[r])); w.is_valid(); ++w) index.add(w->idx());
    const int nk = static_cast<int>(index.global.size());
    const Sparse lw = laplacian_rows(mesh, index, nk, options.weights);
    Eigen::VectorXd inverse_mass(nk);
    for (int k = 0; k < nk; ++k)
      inverse_mass[k] = 1.0 / vertex_mass(mesh, VertexHandle(index.global[k]), options.weights);
    const Sparse lw_free = lw.leftCols(nf);
    a = Sparse(lw_free.transpose()) * (inverse_mass.asDiagonal() * lw);
  }
  const int na = static_cast<int>(index.global.size());
  held_.assign(index.global.begin() + nf, index.global.end());
  A_fh_ = a.rightCols(na - nf);
  const Sparse a_ff = a.leftCols(nf);
  ldlt_.compute(a_ff);
  if (ldlt_.info() != Eigen::Success)
    throw InputError("the fairing system could not be factored (degenerate region geometry)");
}

void FairingSystem::solve(std::vector<Vec3>& field) const {
  const int nh = static_cast<int>(held_.size());
  Eigen::MatrixXd held(nh, 3);
  for (int i = 0; i < nh; ++i)
    for (int c = 0; c < 3; ++c) held(i, c) = field[held_[i]][c];
  const Eigen::MatrixXd rhs = -(A_fh_ * held);
  const Eigen::MatrixXd x = ldlt_.solve(rhs);
  for (std::size_t i = 0; i < free_.size(); ++i) field[free_[i]] = Vec3(x(i, 0), x(i, 1), x(i, 2));
}

Vec3 transform_point(const Eigen::Matrix4d& t, const Vec3& p) {
  const Eigen::Vector3d q =
      t.topLeftCorner<3, 3>() * Eigen::Vector3d(p[0], p[1], p[2]) + t.block<3, 1>(0, 3);
  return Vec3(q.x(), q.y(), q.z());
}

namespace {
std::vector<int> free_of(const Mesh& mesh, const EditRegion& region) {
  validate_region(mesh, region);
  std::vector<char> taken(mesh.n_vertices(), 0);
  for (int v : region.handle) taken[v] = 1;
  std::vector<int> free_vertices;
  for (int v : region.roi)
    if (!taken[v]) {
      taken[v] = 1;  // also drops duplicates in the region list
      free_vertices.push_back(v);
    }
  return free_vertices;
}

std::vector<Vec3> positions_of(const Mesh& mesh) {
  std::vector<Vec3> p(mesh.n_vertices());
  for (auto v : mesh.vertices()) p[v.idx()] = mesh.point(v);
  return p;
}
}  // namespace

FreeformEdit::FreeformEdit(const Mesh& mesh, EditRegion region, FairingOptions options)
    : region_(std::move(region)),
      original_(positions_of(mesh)),
      system_(mesh, free_of(mesh, region_), options) {}

std::vector<Vec3> FreeformEdit::deform(const Eigen::Matrix4d& t) const {
  std::vector<Vec3> displacement(original_.size(), Vec3(0, 0, 0));
  for (int h : region_.handle) displacement[h] = transform_point(t, original_[h]) - original_[h];
  system_.solve(displacement);
  std::vector<Vec3> result = original_;
  for (int v : system_.free_vertices()) result[v] += displacement[v];
  for (int h : region_.handle) result[h] += displacement[h];
  return result;
}

std::vector<Vec3> FreeformEdit::fair(const Eigen::Matrix4d& t) const {
  std::vector<Vec3> result = original_;
  for (int h : region_.handle) result[h] = transform_point(t, original_[h]);
  system_.solve(result);
  return result;
}

}  // namespace dynremesh
