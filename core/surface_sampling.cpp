#include "core/surface_sampling.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/parallel_for.h"

namespace dynremesh {

namespace {

// A double in [0, 1) from the top 53 bits: the same on every platform, unlike
// std::uniform_real_distribution.
double unit_double(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double triangle_area(const Vec3& a, const Vec3& b, const Vec3& c) {
  return 0.5 * cross(b - a, c - a).norm();
}

}  // namespace

std::vector<Vec3> sample_surface(const Mesh& mesh, std::size_t n_samples, std::uint64_t seed) {
  struct Corners {
    Vec3 a, b, c;
    double area;
  };
  std::vector<Corners> faces;
  faces.reserve(mesh.n_faces());
  double total_area = 0.0;
  for (const auto f : mesh.faces()) {
    auto it = mesh.cfv_begin(f);
    const Vec3 a = mesh.point(*it++);
    const Vec3 b = mesh.point(*it++);
    const Vec3 c = mesh.point(*it);
    const double area = triangle_area(a, b, c);
    faces.push_back({a, b, c, area});
    total_area += area;
  }
  std::vector<Vec3> samples;
  if (faces.empty() || n_samples == 0 || !(total_area > 0.0)) return samples;
  samples.reserve(n_samples);

  std::mt19937_64 rng(seed);
  const double per_area = static_cast<double>(n_samples) / total_area;
  double cumulative = 0.0;
  std::size_t emitted = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    cumulative += faces[i].area;
    // The last face takes whatever rounding left over, so the total is exactly n_samples.
    const std::size_t until =
        i + 1 == faces.size()
            ? n_samples
            : std::min(n_samples, static_cast<std::size_t>(std::floor(cumulative * per_area)));
    const Corners& t = faces[i];
    for (; emitted < until; ++emitted) {
      // Uniform point in the triangle: reflect the unit square's upper half onto the lower.
      double u = unit_double(rng);
      double v = unit_double(rng);
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      samples.push_back(t.a + u * (t.b - t.a) + v * (t.c - t.a));
    }
  }
  return samples;
}

OneSidedDistance one_sided_distance(const std::vector<Vec3>& points, const AabbTree& target) {
  OneSidedDistance d;
  if (points.empty() || target.empty()) return d;
  // The queries (2 x up to a million per quality report) in chunks on the machine's threads; the
  // sums below in point order, so the figures are one thread's to the bit.
  std::vector<double> d2(points.size());
  for_each_chunk(points.size(), 4096, default_threads(0),
                 [&](std::size_t, std::size_t begin, std::size_t end) {
                   for (std::size_t i = begin; i < end; ++i)
                     d2[i] = target.closest_point(points[i]).sqr_distance;
                 });
  double sum = 0.0;
  double sum2 = 0.0;
  for (const double x : d2) {
    const double dist = std::sqrt(x);
    d.max = std::max(d.max, dist);
    sum += dist;
    sum2 += x;
  }
  d.samples = points.size();
  d.mean = sum / static_cast<double>(points.size());
  d.rms = std::sqrt(sum2 / static_cast<double>(points.size()));
  return d;
}

}  // namespace dynremesh
