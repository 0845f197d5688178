#include "core/link.h"

#include <cmath>

namespace dynremesh {

LinkPoint normalized(LinkPoint lp) {
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(lp.bary[k] > 0)) lp.bary[k] = 0;
    sum += lp.bary[k];
  }
  if (sum <= 0) {
    lp.bary = Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3);
  } else {
    lp.bary /= sum;
  }
  return lp;
}

LinkPoint link_of_domain_vertex(const Domain& d, int v) {
  const int f = d.vertex_faces(v).front();
  LinkPoint lp{f, Vec3(0, 0, 0)};
  const auto& c = d.corners(f);
  for (int k = 0; k < 3; ++k)
    if (c[k] == v) lp.bary[k] = 1.0;
  return lp;
}

bool is_valid_link(const Domain& d, const LinkPoint& lp, double tol) {
  if (lp.face < 0 || lp.face >= d.num_faces()) return false;
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    if (!std::isfinite(lp.bary[k]) || lp.bary[k] < -tol) return false;
    sum += lp.bary[k];
  }
  return std::abs(sum - 1.0) <= tol * 10;
}

}  // namespace dynremesh
