#pragma once
// A sparse LU without pivoting, stored in the profile (envelope) of a reverse Cuthill-McKee
// ordering: the solver of Floater's systems (shape_preserving.h), A = I - W with W >= 0 and rows
// of W summing to at most 1 (the convex combinations of the interior vertices). Such an A, on a
// connected patch with a boundary, is a nonsingular M-matrix, and Gaussian elimination of an
// M-matrix needs no pivoting (every Schur complement is again an M-matrix, the pivots stay
// positive), so the order may be chosen for fill alone.
//
// Why not Eigen::SparseLU: a local map of a coarse M's 1-ring has a few hundred to a few thousand
// unknowns, and thousands of such maps are built per level; at that size the supernodal LU's
// set-up (COLAMD, symbolic analysis, allocations) costs more than the elimination. A patch of a
// surface numbered by RCM has a profile of about sqrt(n) per row, so the factorization costs about
// n^2 operations in a few flat arrays, with nothing to analyse beyond one breadth-first search.
#include <Eigen/Sparse>
#include <vector>

namespace dynremesh {

class ProfileLu {
 public:
  // Factors the square matrix `a` whose pattern is structurally symmetric (an entry (i, j) implies
  // an entry (j, i), possibly zero). Returns false when a pivot is not positive (not an M-matrix
  // of the kind above): the caller should use a pivoting solver then.
  bool factor(const Eigen::SparseMatrix<double>& a);
  // Solves A x = b for each column of b (after a successful factor()).
  Eigen::MatrixXd solve(const Eigen::MatrixXd& b) const;

  // The reverse Cuthill-McKee order of the graph of `a` (the new position's old index), every
  // component started at a pseudo-peripheral vertex (George and Liu). Deterministic.
  static std::vector<int> rcm_order(const Eigen::SparseMatrix<double>& a);

 private:
  int n_ = 0;
  std::vector<int> perm_;      // new index -> old index
  std::vector<int> first_;     // per row (new index): the first column of its profile
  std::vector<int> start_;     // per row: offset of its profile in lower_ / upper_
  std::vector<double> lower_;  // L(i, first_[i] .. i-1), unit diagonal implied
  std::vector<double> upper_;  // U(first_[i] .. i-1, i): column i of U above the diagonal
  std::vector<double> diag_;   // U(i, i)
};

}  // namespace dynremesh
