#include "core/profile_lu.h"

#include <algorithm>
#include <cstddef>

namespace dynremesh {

namespace {

// The graph of a structurally symmetric matrix without its diagonal, as compressed rows.
struct Graph {
  std::vector<int> offset, neighbors;
  int degree(int v) const { return offset[v + 1] - offset[v]; }
};

Graph graph_of(const Eigen::SparseMatrix<double>& a) {
  const int n = static_cast<int>(a.cols());
  Graph g;
  g.offset.assign(n + 1, 0);
  for (int j = 0; j < n; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it)
      if (it.row() != j) ++g.offset[j + 1];
  for (int j = 0; j < n; ++j) g.offset[j + 1] += g.offset[j];
  g.neighbors.resize(g.offset[n]);
  std::vector<int> fill(g.offset.begin(), g.offset.end() - 1);
  for (int j = 0; j < n; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it)
      if (it.row() != j) g.neighbors[fill[j]++] = static_cast<int>(it.row());
  return g;
}

// Breadth-first levels from root over the vertices of its component; returns the vertices in
// visiting order, neighbours taken by increasing degree (then index): the Cuthill-McKee order.
std::vector<int> cuthill_mckee(const Graph& g, int root, std::vector<int>& level) {
  std::vector<int> order{root};
  level[root] = 0;
  std::vector<int> next;
  for (std::size_t head = 0; head < order.size(); ++head) {
    const int v = order[head];
    next.clear();
    for (int k = g.offset[v]; k < g.offset[v + 1]; ++k)
      if (level[g.neighbors[k]] < 0) {
        level[g.neighbors[k]] = level[v] + 1;
        next.push_back(g.neighbors[k]);
      }
    std::sort(next.begin(), next.end(), [&](int a, int b) {
      return g.degree(a) != g.degree(b) ? g.degree(a) < g.degree(b) : a < b;
    });
    order.insert(order.end(), next.begin(), next.end());
  }
  return order;
}

}  // namespace

std::vector<int> ProfileLu::rcm_order(const Eigen::SparseMatrix<double>& a) {
  const int n = static_cast<int>(a.cols());
  const Graph g = graph_of(a);
  std::vector<int> level(n, -1), order;
  order.reserve(n);
  for (int s = 0; s < n; ++s) {
    if (level[s] >= 0) continue;
    // Pseudo-peripheral root: restart from a least-degree vertex of the last level while the
    // eccentricity grows (a few passes on a patch).
    int root = s, depth = -1;
    std::vector<int> component;
    for (int pass = 0; pass < 8; ++pass) {
      for (int v : component) level[v] = -1;
      component = cuthill_mckee(g, root, level);
      const int last = level[component.back()];
      if (last <= depth) break;
      depth = last;
      int best = component.back();
      for (int v : component)
        if (level[v] == last && g.degree(v) < g.degree(best)) best = v;
      root = best;
    }
    order.insert(order.end(), component.rbegin(), component.rend());
  }
  return order;
}

bool ProfileLu::factor(const Eigen::SparseMatrix<double>& a) {
  n_ = static_cast<int>(a.cols());
  perm_ = rcm_order(a);
  std::vector<int> inverse(n_);
  for (int i = 0; i < n_; ++i) inverse[perm_[i]] = i;
  first_.resize(n_);
  for (int i = 0; i < n_; ++i) first_[i] = i;
  for (int j = 0; j < n_; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) {
      const int r = inverse[it.row()], c = inverse[j];
      first_[std::max(r, c)] = std::min(first_[std::max(r, c)], std::min(r, c));
    }
  start_.assign(n_ + 1, 0);
  for (int i = 0; i < n_; ++i) start_[i + 1] = start_[i] + (i - first_[i]);
  lower_.assign(start_[n_], 0.0);
  upper_.assign(start_[n_], 0.0);
  diag_.assign(n_, 0.0);
  for (int j = 0; j < n_; ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(a, j); it; ++it) {
      const int r = inverse[it.row()], c = inverse[j];
      if (r > c)
        lower_[start_[r] + c - first_[r]] += it.value();
      else if (r < c)
        upper_[start_[c] + r - first_[c]] += it.value();
      else
        diag_[r] += it.value();
    }
  // Doolittle in the profile: row i of L and column i of U from the rows and columns before.
  // L(i, k) = lower_[oi + k] and U(k, i) = upper_[oi + k] for k in [first_[i], i), oi = start_[i]
  // - first_[i]: offsets, not pointers biased before the array (undefined behaviour, and on an
  // empty profile an offset from a null pointer).
  for (int i = 0; i < n_; ++i) {
    const int fi = first_[i];
    const std::ptrdiff_t oi = std::ptrdiff_t(start_[i]) - fi;
    for (int j = fi; j < i; ++j) {
      const int fj = first_[j], k0 = std::max(fi, fj);
      const std::ptrdiff_t oj = std::ptrdiff_t(start_[j]) - fj;
      double sl = 0, su = 0;
      for (int k = k0; k < j; ++k) {
        sl += lower_[oi + k] * upper_[oj + k];
        su += lower_[oj + k] * upper_[oi + k];
      }
      upper_[oi + j] -= su;
      lower_[oi + j] = (lower_[oi + j] - sl) / diag_[j];
    }
    double s = 0;
    for (int k = fi; k < i; ++k) s += lower_[oi + k] * upper_[oi + k];
    diag_[i] -= s;
    if (!(diag_[i] > 1e-12)) return false;
  }
  return true;
}

Eigen::MatrixXd ProfileLu::solve(const Eigen::MatrixXd& b) const {
  Eigen::MatrixXd x(n_, b.cols());
  std::vector<double> y(n_);
  for (int c = 0; c < b.cols(); ++c) {
    for (int i = 0; i < n_; ++i) {
      const std::ptrdiff_t oi = std::ptrdiff_t(start_[i]) - first_[i];
      double s = b(perm_[i], c);
      for (int k = first_[i]; k < i; ++k) s -= lower_[oi + k] * y[k];
      y[i] = s;
    }
    for (int i = n_ - 1; i >= 0; --i) {
      const std::ptrdiff_t oi = std::ptrdiff_t(start_[i]) - first_[i];
      const double xi = y[i] / diag_[i];
      for (int k = first_[i]; k < i; ++k) y[k] -= upper_[oi + k] * xi;
      x(perm_[i], c) = xi;
    }
  }
  return x;
}

}  // namespace dynremesh
