#include "core/distance_estimate.h"

#include <algorithm>
#include <utility>

#include "core/quality.h"
#include "core/surface_sampling.h"

namespace dynremesh {

namespace {

// |p − mean of its neighbours| over the mean length of its edges: 0 on a flat regular ring.
double sharpness(const Mesh& mesh, VertexHandle v) {
  Vec3 sum(0.0);
  double length = 0.0;
  int n = 0;
  for (const auto w : mesh.vv_range(v)) {
    sum += mesh.point(w);
    length += (mesh.point(w) - mesh.point(v)).norm();
    ++n;
  }
  if (n == 0 || !(length > 0.0)) return 0.0;
  return (mesh.point(v) - sum / n).norm() / (length / n);
}

}  // namespace

std::vector<Vec3> probe_vertices(const Mesh& mesh, std::size_t max_count) {
  std::vector<VertexHandle> live;
  for (const auto v : mesh.vertices())
    if (!mesh.is_isolated(v)) live.push_back(v);  // not part of the surface (as in quality())
  std::vector<Vec3> points;
  if (live.size() <= max_count) {
    for (const auto v : live) points.push_back(mesh.point(v));
    return points;
  }
  std::vector<std::pair<double, int>> by_sharpness;  // (−sharpness, index): sharpest first
  by_sharpness.reserve(live.size());
  for (const auto v : live) by_sharpness.emplace_back(-sharpness(mesh, v), v.idx());
  const std::size_t sharp = max_count / 2;
  std::partial_sort(by_sharpness.begin(), by_sharpness.begin() + sharp, by_sharpness.end());
  std::vector<char> taken(mesh.n_vertices(), 0);
  for (std::size_t i = 0; i < sharp; ++i) {
    taken[by_sharpness[i].second] = 1;
    points.push_back(mesh.point(VertexHandle(by_sharpness[i].second)));
  }
  const std::size_t rest = max_count - sharp;
  const std::size_t stride = (live.size() + rest - 1) / rest;
  for (std::size_t i = 0; i < live.size() && points.size() < max_count; i += stride)
    if (!taken[live[i].idx()]) points.push_back(mesh.point(live[i]));
  return points;
}

DistanceEstimator::DistanceEstimator(const Mesh& original, const DistanceEstimateOptions& options)
    : options_(options),
      original_tree_(original),
      original_points_(probe_vertices(original, options.original_vertices)),
      diagonal_(bbox_diagonal(original)) {}

DistanceEstimate DistanceEstimator::estimate(const Mesh& result) const {
  DistanceEstimate e;
  const std::vector<Vec3> samples = sample_surface(result, options_.result_samples, options_.seed);
  const OneSidedDistance forward = one_sided_distance(samples, original_tree_);
  const AabbTree result_tree(result);
  const OneSidedDistance backward = one_sided_distance(original_points_, result_tree);
  e.result_to_original = forward.max;
  e.original_to_result = backward.max;
  e.hausdorff = std::max(forward.max, backward.max);
  e.relative = diagonal_ > 0.0 ? e.hausdorff / diagonal_ : 0.0;
  e.result_samples = forward.samples;
  e.original_samples = backward.samples;
  return e;
}

}  // namespace dynremesh
