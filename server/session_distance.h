#pragma once
// The distance figure of a session's frames (v1::DistanceEstimate): a sampled Hausdorff estimate
// between M and D (core/distance_estimate.h), measured on the worker pool next to the element
// figures. D's side (its AABB tree and vertex subset) is kept per session and rebuilt only when D
// changes (a handle transform moves D; a restore builds a new engine).
#include <chrono>
#include <cstdint>
#include <memory>

#include "core/distance_estimate.h"
#include "core/remesher.h"
#include "dynremesh/v1/remesh.pb.h"

namespace dynremesh::service {

// Measuring every iteration would cost ~10 % of a 100k-face full iteration (M's tree and 25k
// closest-point queries) and more of a late active-set one (~100 ms against 150-300 ms), so a
// measurement waits for at least kDistanceEvery iterations and for the time since the last one
// to reach 1 / kDistanceShare times what that one cost: at most ~5 % of the session's time.
inline constexpr std::uint32_t kDistanceEvery = 4;
inline constexpr double kDistanceShare = 0.05;

class SessionDistance {
 public:
  // D changed: the next measurement rebuilds D's side and is due whatever the iteration.
  void invalidate() { estimator_.reset(); }

  // Whether a frame of `engine`'s state at `iteration` should carry a new measurement: none yet
  // for this D (or this engine), or `final` (the last step of a run, so that a stopped session
  // shows its end state), or kDistanceEvery iterations and the time budget since the last one.
  // Which frames carry a new figure depends on timing; the figure itself does not.
  bool due(const Remesher& engine, std::uint32_t iteration, bool final) const;

  // Measures M against D and sets fig.distance(). Call with the session's engine held.
  void measure(const Remesher& engine, std::uint32_t iteration, v1::Frame& fig);

 private:
  std::unique_ptr<DistanceEstimator> estimator_;
  const Remesher* engine_ = nullptr;                    // whose D estimator_ indexes
  std::uint32_t measured_at_ = 0;                       // iteration of the last measurement
  std::chrono::steady_clock::time_point measured_end_;  // when it finished
  double cost_seconds_ = 0;                             // what it cost
};

}  // namespace dynremesh::service
