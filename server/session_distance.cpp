#include "server/session_distance.h"

namespace dynremesh::service {

bool SessionDistance::due(const Remesher& engine, std::uint32_t iteration, bool final) const {
  if (!estimator_ || engine_ != &engine) return true;
  if (iteration == measured_at_) return false;  // this state is measured already
  if (final) return true;
  if (iteration < measured_at_ + kDistanceEvery) return false;
  const std::chrono::duration<double> since = std::chrono::steady_clock::now() - measured_end_;
  return since.count() * kDistanceShare >= cost_seconds_;
}

void SessionDistance::measure(const Remesher& engine, std::uint32_t iteration, v1::Frame& fig) {
  const auto start = std::chrono::steady_clock::now();
  if (!estimator_ || engine_ != &engine) {
    estimator_ = std::make_unique<DistanceEstimator>(engine.domain().mesh());
    engine_ = &engine;
  }
  const DistanceEstimate e = estimator_->estimate(engine.mesh());
  const double diag = estimator_->diagonal();
  auto relative = [&](double d) { return diag > 0.0 ? d / diag : 0.0; };
  auto* out = fig.mutable_distance();
  out->set_hausdorff_relative(e.relative);
  out->set_result_to_original_relative(relative(e.result_to_original));
  out->set_original_to_result_relative(relative(e.original_to_result));
  out->set_iteration(iteration);
  out->set_result_samples(static_cast<std::uint32_t>(e.result_samples));
  out->set_original_samples(static_cast<std::uint32_t>(e.original_samples));
  measured_at_ = iteration;
  measured_end_ = std::chrono::steady_clock::now();
  cost_seconds_ = std::chrono::duration<double>(measured_end_ - start).count();
}

}  // namespace dynremesh::service
