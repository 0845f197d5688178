#pragma once
// The fairing energies' Hessian (thesis 4.4.1), assembled once for a set of vertices and then cut
// into the linear systems of any subset of them (core/fairing.h). The multi-band hierarchy
// (core/multires.h) solves the same bending energy for several nested sets of free vertices;
// assembling it once instead of once per level saves the cotangents, masses and the sparse
// product L M^-1 L that each level would repeat.
#include <Eigen/SparseCore>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

enum class FairingEnergy { Membrane, ThinPlate };
enum class FairingWeights { Cotangent, Uniform };

class EnergyHessian {
 public:
  // The rows of the symmetric energy Hessian for `rows` (mesh vertex indices, no duplicates),
  // measured on `mesh`'s current geometry: -Lw for the membrane, Lw M^-1 Lw for the thin plate,
  // with Lw the weighted Laplacian (Lw_ii = -sum w_ij) and M the vertex masses.
  EnergyHessian(const Mesh& mesh, const std::vector<int>& rows, FairingEnergy energy,
                FairingWeights weights);

  // rows x columns, row-major: row r is the vertex rows()[r], column c the vertex column(c). The
  // first rows().size() columns are the rows' own vertices, in the same order; the others are
  // the vertices the energy reaches (up to two rings out for the thin plate).
  const Eigen::SparseMatrix<double, Eigen::RowMajor>& matrix() const { return matrix_; }
  const std::vector<int>& rows() const { return rows_; }
  int column(int c) const { return columns_[c]; }
  int num_columns() const { return static_cast<int>(columns_.size()); }
  // The row of mesh vertex v, -1 when v is not a row.
  int row_of(int v) const { return v < static_cast<int>(local_.size()) ? row_of_local(v) : -1; }

 private:
  int row_of_local(int v) const {
    const int l = local_[v];
    return l >= 0 && l < static_cast<int>(rows_.size()) ? l : -1;
  }

  std::vector<int> rows_;
  std::vector<int> columns_;  // per column, the mesh vertex
  std::vector<int> local_;    // per mesh vertex, its column or -1
  Eigen::SparseMatrix<double, Eigen::RowMajor> matrix_;
};

}  // namespace dynremesh
