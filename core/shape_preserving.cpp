#include "core/shape_preserving.h"

#include <Eigen/Dense>
#include <Eigen/SparseLU>
#include <cmath>

#include "core/profile_lu.h"

namespace dynremesh {

namespace {

double angle_between(const Vec3& a, const Vec3& b) {
  const double c = OpenMesh::dot(a, b) / std::max(1e-300, a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0));
}

// Neighbours of every vertex in counter-clockwise order, for interior vertices only (an empty
// list for boundary vertices or when the fan does not close), as compressed rows: a local map of
// a coarse ring has thousands of vertices, and a vector per vertex was a fifth of its build.
struct Rings {
  std::vector<int> offset, neighbors;
  int size(int v) const { return offset[v + 1] - offset[v]; }
  const int* begin(int v) const { return neighbors.data() + offset[v]; }
};

Rings ordered_rings(int n, const std::vector<std::array<int, 3>>& faces,
                    const std::vector<char>& boundary) {
  // next[first[v] ...] maps neighbour j to the following neighbour k for each face (v, j, k).
  std::vector<int> first(n + 1, 0);
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) ++first[f[k] + 1];
  for (int v = 0; v < n; ++v) first[v + 1] += first[v];
  std::vector<std::pair<int, int>> next(first[n]);
  std::vector<int> fill(first.begin(), first.end() - 1);
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) next[fill[f[k]]++] = {f[(k + 1) % 3], f[(k + 2) % 3]};
  Rings rings;
  rings.offset.assign(n + 1, 0);
  rings.neighbors.reserve(first[n]);
  for (int v = 0; v < n; ++v) {
    const std::size_t begin = rings.neighbors.size();
    const int count = first[v + 1] - first[v];
    if (!boundary[v] && count > 0) {
      int j = next[first[v]].first;
      for (int step = 0; step <= count; ++step) {
        rings.neighbors.push_back(j);
        int k = -1;
        for (int i = first[v]; i < first[v + 1]; ++i)
          if (next[i].first == j) k = next[i].second;
        if (k < 0) {
          rings.neighbors.resize(begin);
          break;
        }
        j = k;
        if (j == rings.neighbors[begin]) break;
      }
      if (rings.neighbors.size() - begin != static_cast<std::size_t>(count))
        rings.neighbors.resize(begin);
    }
    rings.offset[v + 1] = static_cast<int>(rings.neighbors.size());
  }
  return rings;
}

// Floater's weights of p with the ring of d points at ring[0..d) into w[0..d): small buffers
// reused across the vertices of a map instead of three vectors per vertex.
void weights_into(const Vec3& p, const Vec3* ring, int d, double* w) {
  thread_local std::vector<double> angles;
  thread_local std::vector<Vec2> q;
  angles.resize(d);
  q.resize(d);
  // Geodesic polar map: lengths kept, angles scaled to sum to 2*pi.
  double total = 0;
  for (int j = 0; j < d; ++j) {
    angles[j] = angle_between(ring[j] - p, ring[(j + 1) % d] - p);
    total += angles[j];
  }
  double phi = 0;
  for (int j = 0; j < d; ++j) {
    const double r = (ring[j] - p).norm();
    q[j] = Vec2(r * std::cos(phi), r * std::sin(phi));
    phi += angles[j] * 2.0 * M_PI / std::max(total, 1e-300);
  }
  // For each neighbour l, the origin lies in a triangle (q_l, q_r, q_r+1); average the
  // barycentric coordinates over all l.
  std::fill(w, w + d, 0.0);
  const Vec2 origin(0, 0);
  for (int l = 0; l < d; ++l) {
    for (int r = 0; r < d; ++r) {
      const int r1 = (r + 1) % d;
      if (r == l || r1 == l) continue;
      const double area = orient2d(q[l], q[r], q[r1]);
      if (std::abs(area) < 1e-300) continue;
      const Eigen::Vector3d b = barycentric2d(origin, q[l], q[r], q[r1]);
      if (b.minCoeff() >= -1e-12) {
        w[l] += b[0];
        w[r] += b[1];
        w[r1] += b[2];
        break;
      }
    }
  }
  double sum = 0;
  for (int j = 0; j < d; ++j) sum += w[j];
  if (sum <= 0) {
    std::fill(w, w + d, 1.0 / d);  // fully degenerate ring: uniform
    return;
  }
  for (int j = 0; j < d; ++j) w[j] /= sum;
}

}  // namespace

std::vector<double> shape_preserving_weights(const Vec3& p, const std::vector<Vec3>& ring) {
  std::vector<double> w(ring.size());
  weights_into(p, ring.data(), static_cast<int>(ring.size()), w.data());
  return w;
}

void FloaterWeightCache::bind(std::uint64_t revision) {
  if (revision == revision_) return;
  revision_ = revision;
  entries_.clear();
}

const double* FloaterWeightCache::weights(int id, const Vec3& p, const int* ring_ids,
                                          const Vec3* ring, int d) {
  if (static_cast<std::size_t>(id) >= entries_.size()) entries_.resize(id + 1);
  Entry& e = entries_[id];
  if (static_cast<int>(e.ring.size()) != d || !std::equal(e.ring.begin(), e.ring.end(), ring_ids)) {
    e.ring.assign(ring_ids, ring_ids + d);
    e.weights.resize(d);
    weights_into(p, ring, d, e.weights.data());
  }
  return e.weights.data();
}

bool FloaterSystem::build(const std::vector<Vec3>& positions,
                          const std::vector<std::array<int, 3>>& faces,
                          const std::vector<char>& boundary, const std::vector<int>* ids,
                          FloaterWeightCache* cache) {
  const int n = static_cast<int>(positions.size());
  const auto rings = ordered_rings(n, faces, boundary);
  unknown_.assign(n, -1);
  m_ = 0;
  for (int v = 0; v < n; ++v)
    if (!boundary[v]) {
      if (rings.size(v) == 0) return false;  // an interior vertex whose fan does not close
      unknown_[v] = m_++;
    }
  terms_.clear();
  if (m_ == 0) return true;

  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(rings.neighbors.size() + m_);
  std::vector<Vec3> ring;
  std::vector<int> ring_ids;
  std::vector<double> fresh;
  for (int v = 0; v < n; ++v) {
    if (unknown_[v] < 0) continue;
    const int d = rings.size(v);
    ring.clear();
    for (int j = 0; j < d; ++j) ring.push_back(positions[rings.begin(v)[j]]);
    const double* w;
    if (cache) {
      ring_ids.clear();
      for (int j = 0; j < d; ++j) ring_ids.push_back((*ids)[rings.begin(v)[j]]);
      w = cache->weights((*ids)[v], positions[v], ring_ids.data(), ring.data(), d);
    } else {
      fresh.resize(d);
      weights_into(positions[v], ring.data(), d, fresh.data());
      w = fresh.data();
    }
    triplets.emplace_back(unknown_[v], unknown_[v], 1.0);
    for (int j = 0; j < d; ++j) {
      const int u = rings.begin(v)[j];
      if (unknown_[u] >= 0)
        triplets.emplace_back(unknown_[v], unknown_[u], -w[j]);
      else
        terms_.push_back({unknown_[v], u, w[j]});
    }
  }
  Eigen::SparseMatrix<double> a(m_, m_);
  a.setFromTriplets(triplets.begin(), triplets.end());
  // I - W of convex weights is an M-matrix: eliminated without pivoting in an RCM profile
  // (profile_lu.h), several times faster than a general sparse LU at local-map sizes and than
  // the dense LU below 200 unknowns. The pivoting LU stays as the fallback.
  pivoting_ = !profile_.factor(a);
  if (pivoting_) {
    lu_.compute(a);
    if (lu_.info() != Eigen::Success) return false;
  }
  return true;
}

bool FloaterSystem::solve(std::vector<Vec2>& uv) const {
  if (m_ == 0) return true;
  // The boundary's terms in the order the rows were assembled: the same sums, bit for bit, as
  // one pass that assembles and fills the right-hand side together.
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(m_, 2);
  for (const Term& t : terms_) {
    rhs(t.row, 0) += t.weight * uv[t.vertex].x();
    rhs(t.row, 1) += t.weight * uv[t.vertex].y();
  }
  const Eigen::MatrixXd x = pivoting_ ? Eigen::MatrixXd(lu_.solve(rhs)) : profile_.solve(rhs);
  if (!x.allFinite()) return false;
  for (std::size_t v = 0; v < unknown_.size(); ++v)
    if (unknown_[v] >= 0) uv[v] = Vec2(x(unknown_[v], 0), x(unknown_[v], 1));
  return true;
}

namespace {

bool parameterize(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& faces,
                  const std::vector<char>& boundary, std::vector<Vec2>& uv,
                  const std::vector<int>* ids, FloaterWeightCache* cache) {
  // One system per thread, reused: its profile arrays keep their capacity, so building a large
  // map (a coarse semi-regular level: ~800 faces) no longer maps, zeroes and unmaps fresh pages
  // for them every time. build() overwrites all of its state.
  thread_local FloaterSystem system;
  return system.build(positions, faces, boundary, ids, cache) && system.solve(uv);
}

}  // namespace

bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv) {
  return parameterize(positions, faces, boundary, uv, nullptr, nullptr);
}

bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv,
                                       const std::vector<int>& ids, FloaterWeightCache& cache) {
  return parameterize(positions, faces, boundary, uv, &ids, &cache);
}

}  // namespace dynremesh
