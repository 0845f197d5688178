#pragma once
#include <algorithm>
#include <functional>
// Sizing fields (the thesis' "user-defined scalar field", abstract and 4.1): one target edge
// length per vertex of D, interpolated linearly through the link (the barycentrics of an M
// vertex's link point). The remesher uses it twice (RemeshParams::sizing):
//   - DCM's band is scaled locally by s(x) = L(x) / T, T the global target: an edge splits above
//     s · eps_max and collapses below s · eps_min, s the mean of its endpoints' scales;
//   - each neighbour's umbrella weight is multiplied by 1 / s(x)^2 (density ~ 1 / L^2), so the
//     particles gather where L is small.
// A field that is constant on a D face gives exactly that constant there, so a uniform field of
// value T scales by exactly 1 and the remesh is bit-identical to one without a field.
#include <string>
#include <vector>

#include "core/domain.h"
#include "core/link.h"

namespace dynremesh {

struct RemeshParams;

class SizingField {
 public:
  // One positive, finite target length per D vertex. Throws InputError otherwise.
  explicit SizingField(std::vector<double> per_vertex);

  static SizingField uniform(const Domain& d, double length);
  // Curvature-adaptive with chord tolerance eps: L = sqrt(6 eps / kappa - 3 eps^2) (the edge of
  // an equilateral triangle whose circumcircle deviates by eps from a sphere of radius 1/kappa),
  // clamped to [min_edge, max_edge]; kappa is max_abs_curvature() at the vertex. kappa = 0 gives
  // max_edge; above kappa = 1/eps (a radius below the tolerance, where the formula drops to 0
  // and then has no value) L = sqrt(3)/kappa, its value at 1/eps, so L decreases monotonically.
  static SizingField curvature(const Domain& d, double tolerance, double min_edge, double max_edge);
  // A user file with one value per D vertex, in the order of the mesh file: plain text (one
  // number per line; blank lines and lines starting with '#' are skipped) or JSON (an array of
  // numbers, or {"format": "dynremesh-sizing", "version": 1, "values": [...]}). Throws InputError
  // naming the file and the line (text) or the entry (JSON).
  static SizingField from_file(const std::string& path, const Domain& d);

  std::size_t size() const { return values_.size(); }
  double at_vertex(int v) const { return values_[v]; }
  const std::vector<double>& values() const { return values_; }
  // L at a link point: the barycentric mix of its face's corner values (exactly the value when
  // the three are equal).
  double at(const Domain& d, const LinkPoint& lp) const;
  double median() const;
  // True when every vertex has the same value (the field then changes nothing but the target).
  bool is_uniform() const {
    return std::adjacent_find(values_.begin(), values_.end(), std::not_equal_to<>()) ==
           values_.end();
  }

 private:
  std::vector<double> values_;
};

// The maximum absolute principal curvature at every D vertex, from a least-squares quadric fit
// z = a x^2 + b xy + c y^2 + d x + e y over the vertex's 2-ring in the frame of its area-weighted
// normal (the shape operator of that graph at the vertex). Fewer than five neighbours: the
// three-term fit without the linear part; fewer than three: 0. The fit is then averaged over
// the 1-ring `smoothing` times: on scans the per-vertex fit is noisy at D's own resolution, finer
// than any remesh coarser than D can follow.
constexpr int kDefaultCurvatureSmoothing = 2;
std::vector<double> max_abs_curvature(const Domain& d, int smoothing = kDefaultCurvatureSmoothing);

// The curvature rule above for one vertex.
double curvature_target_length(double kappa, double tolerance, double min_edge, double max_edge);

// s(x) = L(x) / T at a link point; exactly 1 without a sizing field.
double band_scale(const RemeshParams& p, const Domain& d, const LinkPoint& lp);

}  // namespace dynremesh
