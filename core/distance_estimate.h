#pragma once
// A cheap two-sided distance estimate between a remeshed surface M and its domain D, for
// monitoring a running remesh frame by frame. quality() measures the full Metro-style Hausdorff
// distance with 10⁵–10⁶ samples per side; this one takes few, fixed-count samples so that it
// costs a small fraction of an iteration, and reuses the same pieces (sample_surface,
// one_sided_distance, AabbTree). It is a lower bound of the true Hausdorff distance (a maximum
// over a subset of points), deterministic for the same meshes and options.
//
// D's side (its tree, its point subset, its diagonal) is built once by the constructor: build a
// new estimator when D's positions change. M's tree is built by each estimate().
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/aabb_tree.h"
#include "core/mesh.h"

namespace dynremesh {

struct DistanceEstimateOptions {
  // M → D: this many area-weighted points on M's faces (sample_surface).
  std::size_t result_samples = 20'000;
  // D → M: at most this many of D's vertices (probe_vertices): a fixed subset.
  std::size_t original_vertices = 5'000;
  std::uint64_t seed = 1;  // of sample_surface
};

struct DistanceEstimate {
  double result_to_original = 0.0;  // max distance of M's samples to D (absolute)
  double original_to_result = 0.0;  // max distance of D's vertex subset to M (absolute)
  double hausdorff = 0.0;           // the larger of the two
  double relative = 0.0;            // hausdorff / D's bbox diagonal (0 if that is 0)
  std::size_t result_samples = 0;
  std::size_t original_samples = 0;
};

// At most `max_count` of the mesh's live, non-isolated vertices (all of them if there are no
// more): the sharpest half first — largest |p − mean of its neighbours| / mean edge length of its
// ring, where a smoother or coarser M departs from D the most (ridges, spikes, scan noise) — then
// every k-th of the others by index, to cover the rest. Ties go to the lower index: the same
// mesh always gives the same points.
std::vector<Vec3> probe_vertices(const Mesh& mesh, std::size_t max_count);

class DistanceEstimator {
 public:
  explicit DistanceEstimator(const Mesh& original, const DistanceEstimateOptions& options = {});

  DistanceEstimate estimate(const Mesh& result) const;

  double diagonal() const { return diagonal_; }
  const DistanceEstimateOptions& options() const { return options_; }

 private:
  DistanceEstimateOptions options_;
  AabbTree original_tree_;
  std::vector<Vec3> original_points_;
  double diagonal_ = 0.0;
};

}  // namespace dynremesh
