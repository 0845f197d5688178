#pragma once
// Multiresolution modeling with multi-band detail (thesis 4.4.2-4.4.4). The region of an edit is
// decomposed into a hierarchy of smoother versions S_0 (the fair surface, smoothest), S_1, ...,
// S_m (the original), all with the original connectivity. The detail of S_{i+1} is stored per
// free region vertex as a PhongCoord on S_i (base triangle, alpha, beta, h on the Phong normal
// field). An edit re-solves only S_0 with the handle moved (FairingSystem: a back-substitution)
// and rebuilds S_1', ..., S_m' coarse to fine from the stored detail.
//
// The levels: S_i for 0 < i < m keeps n_i of the region's free vertices at their original
// positions and places the others at the bending-energy (thin-plate) minimiser, n_i a geometric
// sequence n_i = n_free / ratio^(m - i). The thesis keeps the survivors of an incremental
// decimation and re-inserts the rest by the same bending-energy minimisation; here the kept
// vertices are a nested pseudo-random subset (fixed seed, so the hierarchy is deterministic).
// The smoothing operator, the geometric count sequence and the nesting are the thesis'; what
// differs is which vertices survive (decimation would keep those carrying the largest error).
// This avoids a decimation with its own error metric and reversal bookkeeping and costs one
// extra factorization per level at build time, nothing per edit.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "core/domain.h"
#include "core/fairing.h"
#include "core/phong_detail.h"

namespace dynremesh {

struct MultiresOptions {
  int levels = 5;       // meshes in the hierarchy, S_0 .. S_m (m = levels - 1 >= 1)
  double ratio = 4.0;   // n_{i+1} / n_i
  FairingOptions base;  // the energy and weights of the smooth base S_0 (the edit)
};

struct MultiresStats {
  int free_vertices = 0;
  std::vector<int> kept_per_level;  // n_i, S_0 .. S_m
  int walked = 0;                   // detail vectors whose base triangle is not in the one-ring
  double max_abs_h = 0;             // the longest detail offset
  // Wall seconds of the build's phases (figures for the benchmark, not part of the result).
  double assemble_s = 0;  // the bending energy's Hessian, once for every level
  double systems_s = 0;   // cutting, factoring and solving the level systems (concurrently)
  double normals_s = 0;   // every level's vertex normals
  double encode_s = 0;    // the detail of every level on the next smoother one
};

class MultiresEdit {
 public:
  // Throws InputError for a bad region or options.
  MultiresEdit(const Mesh& mesh, EditRegion region, MultiresOptions options = {});

  // All vertex positions after moving the handle by `t`. Identity reproduces the mesh (up to the
  // Newton tolerance of the detail encoding).
  const std::vector<Vec3>& edit(const Eigen::Matrix4d& t);

  int num_levels() const { return static_cast<int>(levels_.size()); }
  // The unedited S_i (0: smoothest, num_levels() - 1: the original).
  const std::vector<Vec3>& level(int i) const { return levels_[i]; }
  // After edit(): S_i'.
  const std::vector<Vec3>& edited_level(int i) const { return edited_[i]; }
  const Domain& topology() const { return topology_; }
  const MultiresStats& stats() const { return stats_; }
  const std::vector<int>& free_vertices() const { return free_; }

 private:
  void build_levels(const MultiresOptions& options);
  void encode_details();
  // The detail of `p` (free vertex `vertex` on the finer level) on `base`; counts a base
  // triangle outside the vertex's one-ring in `walked`.
  PhongCoord encode(int vertex, const std::vector<Vec3>& base,
                    const std::vector<Vec3>& base_normals, const Vec3& p, int& walked) const;

  Domain topology_;
  EditRegion region_;
  std::vector<int> free_;
  std::vector<int> changing_normals_;  // region vertices and their one-ring
  std::unique_ptr<FairingSystem> base_;
  std::vector<std::vector<Vec3>> levels_;
  std::vector<std::vector<Vec3>> level_normals_;
  std::vector<std::vector<PhongCoord>> details_;  // details_[i][k]: free_[k] of S_{i+1} on S_i
  std::vector<std::vector<Vec3>> edited_;
  std::vector<Vec3> normals_;  // work buffer
  MultiresStats stats_;
};

}  // namespace dynremesh
