// The profile LU of Floater's systems (core/profile_lu.h): the same solution as a pivoting sparse
// LU on M-matrices of convex weights, a refusal where pivoting would be needed, and an RCM order
// that is a permutation keeping the profile narrow.
#include <gtest/gtest.h>

#include <Eigen/SparseLU>
#include <algorithm>
#include <numeric>
#include <random>

#include "core/profile_lu.h"

using namespace dynremesh;

namespace {

// I - W on the interior of an n x n grid graph (8-neighbour stencil, as a triangulated grid has
// at most), W random convex weights over all neighbours, boundary neighbours moved to the right
// side; unknowns numbered in a random order (as D's vertex numbers are for a local domain).
struct System {
  Eigen::SparseMatrix<double> a;
  Eigen::MatrixXd rhs;
};

System convex_weight_system(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> weight(0.1, 1.0);
  const int m = (n - 2) * (n - 2);
  std::vector<int> number(m);
  std::iota(number.begin(), number.end(), 0);
  std::shuffle(number.begin(), number.end(), rng);
  auto unknown = [&](int i, int j) {
    return (i <= 0 || j <= 0 || i >= n - 1 || j >= n - 1) ? -1 : number[(i - 1) * (n - 2) + j - 1];
  };
  std::vector<Eigen::Triplet<double>> triplets;
  System s;
  s.rhs = Eigen::MatrixXd::Zero(m, 2);
  for (int i = 1; i < n - 1; ++i)
    for (int j = 1; j < n - 1; ++j) {
      const int row = unknown(i, j);
      const int di[6] = {1, -1, 0, 0, 1, -1}, dj[6] = {0, 0, 1, -1, 1, -1};
      double w[6], total = 0;
      for (double& x : w) total += (x = weight(rng));
      triplets.emplace_back(row, row, 1.0);
      for (int k = 0; k < 6; ++k) {
        const int col = unknown(i + di[k], j + dj[k]);
        if (col >= 0)
          triplets.emplace_back(row, col, -w[k] / total);
        else
          s.rhs.row(row) += Eigen::RowVector2d(i + di[k], j + dj[k]) * (w[k] / total);
      }
    }
  s.a.resize(m, m);
  s.a.setFromTriplets(triplets.begin(), triplets.end());
  return s;
}

}  // namespace

TEST(ProfileLu, SolvesConvexWeightSystemsLikeThePivotingLu) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const System s = convex_weight_system(24, seed);
    ProfileLu profile;
    ASSERT_TRUE(profile.factor(s.a));
    const Eigen::MatrixXd x = profile.solve(s.rhs);
    Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
    lu.compute(s.a);
    ASSERT_EQ(lu.info(), Eigen::Success);
    const Eigen::MatrixXd reference = lu.solve(s.rhs);
    EXPECT_LT((x - reference).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT((s.a * x - s.rhs).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ProfileLu, RefusesAMatrixThatNeedsPivoting) {
  // [[0, 1], [1, 0]]: the first pivot is zero.
  Eigen::SparseMatrix<double> a(2, 2);
  std::vector<Eigen::Triplet<double>> t{{0, 1, 1.0}, {1, 0, 1.0}, {0, 0, 0.0}};
  a.setFromTriplets(t.begin(), t.end());
  ProfileLu profile;
  EXPECT_FALSE(profile.factor(a));
}

TEST(ProfileLu, RcmOrderIsAPermutationWithANarrowProfile) {
  const System s = convex_weight_system(24, 7);
  const std::vector<int> order = ProfileLu::rcm_order(s.a);
  const int m = static_cast<int>(s.a.cols());
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(m);
  std::iota(all.begin(), all.end(), 0);
  ASSERT_EQ(sorted, all);
  std::vector<int> position(m);
  for (int i = 0; i < m; ++i) position[order[i]] = i;
  int bandwidth = 0;
  for (int j = 0; j < m; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(s.a, j); it; ++it)
      bandwidth = std::max(bandwidth, std::abs(position[it.row()] - position[j]));
  // A 22 x 22 grid of unknowns: RCM's bandwidth is about two grid rows, a random order's ~m.
  EXPECT_LE(bandwidth, 3 * 22);
}
