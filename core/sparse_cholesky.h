#pragma once
// Sparse Cholesky factorization of a symmetric positive (semi)definite matrix, with a choice of
// backend. The fairing and bending systems (core/fairing.h) are 2D-mesh bi-Laplacians whose
// factors fill in far beyond the matrix; CHOLMOD's supernodal LL^T does that fill with dense
// BLAS kernels and, with OpenBLAS, is several times faster than Eigen's column-by-column
// SimplicialLDLT on them (whole bunny, 34.5k unknowns, 4.5M factor entries: 0.37 s against
// 1.35 s CPU; with the reference BLAS only about 2x). CHOLMOD is optional at build time
// (libsuitesparse-dev); without it only SimplicialLDLT is available.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>

namespace dynremesh {

enum class CholeskySolver {
  Default,            // CholmodSupernodal when built with CHOLMOD, else SimplicialLDLT
  SimplicialLDLT,     // Eigen's, AMD ordering
  CholmodSupernodal,  // CHOLMOD supernodal LL^T, AMD ordering
};

// Whether the solver can be used in this build (Default and SimplicialLDLT always can).
bool cholesky_solver_available(CholeskySolver solver);

// The backend `Default` stands for in this build.
CholeskySolver resolve_cholesky_solver(CholeskySolver solver);

class SparseCholesky {
 public:
  // Throws InputError when `solver` is not available in this build.
  explicit SparseCholesky(CholeskySolver solver = CholeskySolver::Default);
  ~SparseCholesky();
  SparseCholesky(SparseCholesky&&) noexcept;
  SparseCholesky& operator=(SparseCholesky&&) noexcept;

  // Factors the symmetric matrix `a`; only its lower triangle is read. False when it is not
  // positive definite enough for the backend; the supernodal LL^T then retries with SimplicialLDLT,
  // which accepts the tiny pivots of a barely anchored region.
  bool compute(const Eigen::SparseMatrix<double>& a);

  // x = A^-1 b for every column of b. Only after a successful compute(). Not for concurrent
  // calls on one object: CHOLMOD keeps its workspace in the factor's object.
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  // The backend that produced the current factor.
  CholeskySolver used() const { return used_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  CholeskySolver requested_;
  CholeskySolver used_;
};

}  // namespace dynremesh
