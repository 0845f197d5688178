#include "core/fairing.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/errors.h"

namespace dynremesh {

namespace {

using Sparse = Eigen::SparseMatrix<double>;
using RowSparse = Eigen::SparseMatrix<double, Eigen::RowMajor>;
using Triplet = Eigen::Triplet<double>;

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
    : FairingSystem(mesh, EnergyHessian(mesh, free_vertices, options.energy, options.weights),
                    free_vertices, options.solver) {}

FairingSystem::FairingSystem(const Mesh& mesh, const EnergyHessian& energy,
                             const std::vector<int>& free_vertices, CholeskySolver solver)
    : free_(free_vertices), factor_(solver) {
  const int nf = static_cast<int>(free_.size());
  std::vector<int> local(mesh.n_vertices(), -1);
  for (int k = 0; k < nf; ++k) {
    if (local[free_[k]] >= 0) throw InputError("a free vertex is listed twice");
    local[free_[k]] = k;
  }
  check_anchored(mesh, free_, local);
  // Cut the free rows into free columns (A_ff) and held columns (A_fh); held vertices are
  // numbered as the rows reach them. A_ff is symmetric and both backends read only its lower
  // triangle, so free row k is filled in as column k from the diagonal down.
  std::vector<int> free_column(energy.num_columns()), held_column(energy.num_columns(), -1);
  for (int c = 0; c < energy.num_columns(); ++c) free_column[c] = local[energy.column(c)];
  Eigen::VectorXi ff_count = Eigen::VectorXi::Zero(nf), fh_count = Eigen::VectorXi::Zero(nf);
  std::vector<int> rows(nf);
  for (int k = 0; k < nf; ++k) {
    rows[k] = energy.row_of(free_[k]);
    if (rows[k] < 0)
      throw InputError("free vertex " + std::to_string(free_[k]) + " is not in the energy's rows");
    for (RowSparse::InnerIterator it(energy.matrix(), rows[k]); it; ++it) {
      const int f = free_column[it.col()];
      if (f >= 0) {
        ff_count[k] += f >= k;
        continue;
      }
      ++fh_count[k];
      int& h = held_column[it.col()];
      if (h < 0) h = static_cast<int>(held_.size()), held_.push_back(energy.column(it.col()));
    }
  }
  Sparse a_ff(nf, nf);
  a_ff.reserve(ff_count);
  A_fh_.resize(nf, static_cast<int>(held_.size()));
  A_fh_.reserve(fh_count);
  for (int k = 0; k < nf; ++k)
    for (RowSparse::InnerIterator it(energy.matrix(), rows[k]); it; ++it) {
      const int f = free_column[it.col()];
      if (f >= k)
        a_ff.insert(f, k) = it.value();
      else if (f < 0)
        A_fh_.insert(k, held_column[it.col()]) = it.value();
    }
  a_ff.makeCompressed();
  A_fh_.makeCompressed();
  if (!factor_.compute(a_ff))
    throw InputError("the fairing system could not be factored (degenerate region geometry)");
}

void FairingSystem::solve(std::vector<Vec3>& field) const {
  const int nh = static_cast<int>(held_.size());
  Eigen::MatrixXd held(nh, 3);
  for (int i = 0; i < nh; ++i)
    for (int c = 0; c < 3; ++c) held(i, c) = field[held_[i]][c];
  const Eigen::MatrixXd rhs = -(A_fh_ * held);
  const Eigen::MatrixXd x = factor_.solve(rhs);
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
