#include "core/remesh_params.h"

#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

EdgeTargets EdgeTargets::from_length(double target) {
  return EdgeTargets{0.8 * target, 4.0 / 3.0 * target, true};
}

EdgeTargets EdgeTargets::from_band(double eps_min, double eps_max) {
  return EdgeTargets{eps_min, eps_max, false};
}

double EdgeTargets::target() const {
  return from_target_length ? eps_max * 0.75 : std::sqrt(eps_min * eps_max);
}

void EdgeTargets::validate() const {
  std::ostringstream msg;
  if (!std::isfinite(eps_min) || !std::isfinite(eps_max) || !(eps_min > 0) || !(eps_max > 0)) {
    msg << "edge-length targets must be positive and finite (eps_min=" << eps_min
        << ", eps_max=" << eps_max << ")";
    throw InputError(msg.str());
  }
  if (!from_target_length && !(eps_max > 2 * eps_min)) {
    msg << "eps_max must exceed 2*eps_min (eps_min=" << eps_min << ", eps_max=" << eps_max
        << "): otherwise a split creates edges shorter than eps_min";
    throw InputError(msg.str());
  }
}

}  // namespace dynremesh
