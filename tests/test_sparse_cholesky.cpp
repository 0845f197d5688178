// The sparse Cholesky backends (core/sparse_cholesky.h): same solutions, and the supernodal
// LL^T hands a matrix it cannot factor to SimplicialLDLT.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <vector>

#include "core/sparse_cholesky.h"

namespace dynremesh {
namespace {

using Sparse = Eigen::SparseMatrix<double>;

// The 1D second-difference matrix with `diagonal` on the diagonal (SPD for diagonal > 2).
Sparse tridiagonal(int n, double diagonal) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i) {
    t.emplace_back(i, i, diagonal);
    if (i + 1 < n) t.emplace_back(i + 1, i, -1.0), t.emplace_back(i, i + 1, -1.0);
  }
  Sparse a(n, n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

TEST(SparseCholesky, BackendsSolveTheSameSystem) {
  const Sparse a = tridiagonal(200, 2.5);
  Eigen::MatrixXd b(200, 3);
  for (int i = 0; i < 200; ++i) b.row(i) << 1.0, i * 0.01, (i % 7) - 3.0;
  for (CholeskySolver s : {CholeskySolver::SimplicialLDLT, CholeskySolver::CholmodSupernodal}) {
    if (!cholesky_solver_available(s)) continue;
    SparseCholesky f(s);
    ASSERT_TRUE(f.compute(a));
    EXPECT_EQ(f.used(), s);
    const Eigen::MatrixXd x = f.solve(b);
    EXPECT_LE((a * x - b).norm(), 1e-12 * b.norm());
  }
}

TEST(SparseCholesky, SupernodalFallsBackToLdltOnANegativePivot) {
  if (!cholesky_solver_available(CholeskySolver::CholmodSupernodal))
    GTEST_SKIP() << "built without CHOLMOD";
  // Symmetric and nonsingular but indefinite: LL^T fails, LDL^T factors it.
  Sparse a = tridiagonal(50, 2.5);
  a.coeffRef(10, 10) = -3.0;
  SparseCholesky f(CholeskySolver::CholmodSupernodal);
  ASSERT_TRUE(f.compute(a));
  EXPECT_EQ(f.used(), CholeskySolver::SimplicialLDLT);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Ones(50, 1);
  EXPECT_LE((a * f.solve(b) - b).norm(), 1e-10);
  // The next matrix gets the supernodal backend again.
  ASSERT_TRUE(f.compute(tridiagonal(50, 2.5)));
  EXPECT_EQ(f.used(), CholeskySolver::CholmodSupernodal);
}

TEST(SparseCholesky, DefaultIsTheBestAvailableBackend) {
  const CholeskySolver d = resolve_cholesky_solver(CholeskySolver::Default);
  EXPECT_EQ(d, cholesky_solver_available(CholeskySolver::CholmodSupernodal)
                   ? CholeskySolver::CholmodSupernodal
                   : CholeskySolver::SimplicialLDLT);
}

}  // namespace
}  // namespace dynremesh
