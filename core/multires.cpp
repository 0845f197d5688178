#include "core/multires.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <random>
#include <string>

#include "core/errors.h"

namespace dynremesh {

namespace {
constexpr unsigned kLevelSeed = 20040101;

std::vector<int> free_vertices_of(const Mesh& mesh, const EditRegion& region) {
  validate_region(mesh, region);
  std::vector<char> taken(mesh.n_vertices(), 0);
  for (int v : region.handle) taken[v] = 1;
  std::vector<int> out;
  for (int v : region.roi)
    if (!taken[v]) taken[v] = 1, out.push_back(v);
  return out;
}

// Fisher-Yates with mt19937 draws, written out so the order does not depend on the standard
// library's std::shuffle.
std::vector<int> deterministic_order(std::vector<int> v) {
  std::mt19937 rng(kLevelSeed);
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
  return v;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::vector<Vec3> positions_of(const Mesh& mesh) {
  std::vector<Vec3> p(mesh.n_vertices());
  for (auto v : mesh.vertices()) p[v.idx()] = mesh.point(v);
  return p;
}
}  // namespace

MultiresEdit::MultiresEdit(const Mesh& mesh, EditRegion region, MultiresOptions options)
    : topology_(mesh), region_(std::move(region)), free_(free_vertices_of(mesh, region_)) {
  if (options.levels < 2 || options.levels > 32)
    throw InputError("--levels must be between 2 and 32 (got " + std::to_string(options.levels) +
                     ")");
  if (!(options.ratio > 1)) throw InputError("the level ratio must be greater than 1");
  std::vector<char> mark(mesh.n_vertices(), 0);
  for (int v : region_.roi)
    for (int f : topology_.vertex_faces(v))
      for (int c : topology_.corners(f))
        if (!mark[c]) mark[c] = 1, changing_normals_.push_back(c);
  build_levels(options);
  const auto start = std::chrono::steady_clock::now();
  encode_details();
  stats_.encode_s = seconds_since(start);
  edited_ = levels_;
}

void MultiresEdit::build_levels(const MultiresOptions& options) {
  const Mesh& mesh = topology_.mesh();
  const std::vector<Vec3> original = positions_of(mesh);
  const int m = options.levels - 1;
  const int nf = static_cast<int>(free_.size());
  const std::vector<int> order = deterministic_order(free_);
  stats_.free_vertices = nf;
  levels_.assign(options.levels, original);
  stats_.kept_per_level.assign(options.levels, 0);
  stats_.kept_per_level[m] = nf;
  // Every intermediate level minimises the same bending energy over a subset of the free
  // vertices (and so does the base with the default thin-plate energy): one assembly, cut per
  // level.
  auto start = std::chrono::steady_clock::now();
  const EnergyHessian bending(mesh, free_, FairingEnergy::ThinPlate, options.base.weights);
  stats_.assemble_s = seconds_since(start);
  start = std::chrono::steady_clock::now();
  const CholeskySolver solver = options.base.solver;
  // The base and the intermediate levels are independent systems, and factoring them is most of
  // the build: they run concurrently. Each task writes only its own level (or base_), so the
  // result is the one of a sequential build.
  std::vector<std::future<void>> tasks;
  tasks.push_back(std::async(std::launch::async, [&] {
    base_ = options.base.energy == FairingEnergy::ThinPlate
                ? std::make_unique<FairingSystem>(mesh, bending, free_, solver)
                : std::make_unique<FairingSystem>(mesh, free_, options.base);
    base_->solve(levels_[0]);  // S_0: the fair surface with the handle where it is
  }));
  std::vector<int> copies_of_base;
  for (int i = 1; i < m; ++i) {
    const int kept = static_cast<int>(std::lround(nf / std::pow(options.ratio, m - i)));
    stats_.kept_per_level[i] = kept;
    if (kept == 0) {
      copies_of_base.push_back(i);
      continue;
    }
    if (kept >= nf) continue;
    tasks.push_back(std::async(std::launch::async, [&, i, kept] {
      const std::vector<int> released(order.begin() + kept, order.end());
      FairingSystem(mesh, bending, released, solver).solve(levels_[i]);
    }));
  }
  for (auto& t : tasks) t.wait();
  for (auto& t : tasks) t.get();  // rethrows the first failure, after every task has ended
  for (int i : copies_of_base) levels_[i] = levels_[0];
  stats_.systems_s = seconds_since(start);
  start = std::chrono::steady_clock::now();
  level_normals_.assign(options.levels, std::vector<Vec3>(original.size()));
  std::vector<int> all(original.size());
  for (std::size_t v = 0; v < all.size(); ++v) all[v] = static_cast<int>(v);
  for (int i = 0; i <= m; ++i) update_vertex_normals(topology_, levels_[i], all, level_normals_[i]);
  normals_ = level_normals_[0];
  stats_.normals_s = seconds_since(start);
}

PhongCoord MultiresEdit::encode(int vertex, const std::vector<Vec3>& base,
                                const std::vector<Vec3>& base_normals, const Vec3& p,
                                int& walked) const {
  // The base point is near the vertex's own position on the smoother level: try its one-ring
  // first and walk from the best of those only if none contains it.
  PhongCoord best;
  double best_min = -1e300;
  for (int f : topology_.vertex_faces(vertex)) {
    const PhongBase b = solve_phong_base(phong_triangle(topology_, base, base_normals, f), p);
    if (!b.converged) continue;
    if (b.min_coordinate() >= -1e-12) return {f, b.alpha, b.beta, b.h};
    if (b.min_coordinate() > best_min)
      best_min = b.min_coordinate(), best = {f, b.alpha, b.beta, b.h};
  }
  ++walked;
  const int start = best.face >= 0 ? best.face : topology_.vertex_faces(vertex).front();
  return locate_phong_base(topology_, base, base_normals, start, p);
}

void MultiresEdit::encode_details() {
  const int m = num_levels() - 1;
  details_.assign(m, std::vector<PhongCoord>(free_.size()));
  // Each level's detail depends only on the unedited levels: one task per level, each with its
  // own counters, summed in level order afterwards (the same figures as a sequential loop).
  std::vector<int> walked(m, 0);
  std::vector<double> max_h(m, 0.0);
  std::vector<std::future<void>> tasks;
  for (int i = 0; i < m; ++i)
    tasks.push_back(std::async(std::launch::async, [&, i] {
      for (std::size_t k = 0; k < free_.size(); ++k) {
        const int v = free_[k];
        details_[i][k] = encode(v, levels_[i], level_normals_[i], levels_[i + 1][v], walked[i]);
        max_h[i] = std::max(max_h[i], std::abs(details_[i][k].h));
      }
    }));
  for (auto& t : tasks) t.wait();
  for (auto& t : tasks) t.get();
  for (int i = 0; i < m; ++i) {
    stats_.walked += walked[i];
    stats_.max_abs_h = std::max(stats_.max_abs_h, max_h[i]);
  }
}

const std::vector<Vec3>& MultiresEdit::edit(const Eigen::Matrix4d& t) {
  // Only region vertices change: outside the region every level equals the original (edited_
  // starts as a copy of levels_), so an edit touches O(region) entries, not O(mesh).
  std::vector<Vec3>& s0 = edited_[0];
  for (int v : free_) s0[v] = levels_[0][v];
  std::vector<Vec3> moved(region_.handle.size());
  for (std::size_t k = 0; k < moved.size(); ++k)
    moved[k] = transform_point(t, levels_[0][region_.handle[k]]);
  for (std::size_t k = 0; k < moved.size(); ++k) s0[region_.handle[k]] = moved[k];
  base_->solve(s0);
  // Outside the region and its one-ring, normals never change; inside, each level's normals
  // follow its edited positions. The handle moves rigidly with t on every level.
  for (int i = 0; i + 1 < num_levels(); ++i) {
    update_vertex_normals(topology_, edited_[i], changing_normals_, normals_);
    std::vector<Vec3>& next = edited_[i + 1];
    for (std::size_t k = 0; k < moved.size(); ++k) next[region_.handle[k]] = moved[k];
    for (std::size_t k = 0; k < free_.size(); ++k)
      next[free_[k]] = reconstruct(topology_, edited_[i], normals_, details_[i][k]);
  }
  return edited_.back();
}

}  // namespace dynremesh
