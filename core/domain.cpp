#include "core/domain.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/geometry.h"

namespace dynremesh {

namespace {
std::uint64_t new_revision() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}
}  // namespace

Domain::Domain(Mesh mesh) : mesh_(std::move(mesh)), revision_(new_revision()) {
  // Handles must be dense: a domain is built from a compact mesh.
  if (mesh_.has_face_status()) mesh_.garbage_collection();
  const int nf = static_cast<int>(mesh_.n_faces());
  corners_.resize(nf);
  neighbors_.resize(nf);
  normals_.resize(nf);
  areas_.resize(nf);
  centroids_.resize(nf);
  lengths_.resize(nf);
  for (auto f : mesh_.faces()) {
    int k = 0;
    for (auto h : f.halfedges()) {
      corners_[f.idx()][k] = h.from().idx();
      auto opposite = h.opp().face();
      neighbors_[f.idx()][k] = opposite.is_valid() ? opposite.idx() : -1;
      ++k;
    }
    update_face(f.idx());
  }
  vertex_faces_.resize(mesh_.n_vertices());
  for (auto v : mesh_.vertices())
    for (auto f : v.faces()) vertex_faces_[v.idx()].push_back(f.idx());
  update_extent();
  build_patches();
}

void Domain::build_patches() {
  patches_.assign(corners_.size(), -1);
  std::vector<int> queue;
  for (int seed = 0; seed < num_faces(); ++seed) {
    if (patches_[seed] >= 0) continue;
    const int id = num_patches();
    queue.assign(1, seed);
    patches_[seed] = id;
    for (std::size_t head = 0; head < queue.size(); ++head)
      for (int g : neighbors_[queue[head]])
        if (g >= 0 && patches_[g] < 0 && queue.size() < std::size_t{kPatchFaces}) {
          patches_[g] = id;
          queue.push_back(g);
        }
    patch_sizes_.push_back(static_cast<int>(queue.size()));
  }
}

void Domain::update_face(int f) {
  const auto& c = corners_[f];
  const Vec3 n = triangle_normal_unnormalized(point(c[0]), point(c[1]), point(c[2]));
  const double len = n.norm();
  areas_[f] = 0.5 * len;
  normals_[f] = len > 0 ? Vec3(n / len) : Vec3(0, 0, 0);
  centroids_[f] = (point(c[0]) + point(c[1]) + point(c[2])) / 3.0;
  for (int k = 0; k < 3; ++k) lengths_[f][k] = (point(c[(k + 1) % 3]) - point(c[k])).sqrnorm();
}

namespace {
double strain_of(const std::array<double, 3>& now, const std::array<double, 3>& reference) {
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(reference[k] > 0)) {
      if (now[k] != reference[k]) return HUGE_VAL;
      continue;
    }
    worst = std::max(worst, std::abs(std::sqrt(now[k] / reference[k]) - 1.0));
  }
  return worst;
}

// |sqrt(q) - 1| <= t  <=>  lo <= q <= hi for the ratio q of squared lengths (lo < 0: none).
// Ratios farther than kHair (relative) from a bound are decided by the bounds alone.
constexpr double kHair = 1e-12;
struct RatioBand {
  double lo, hi;
};
RatioBand ratio_band(double tolerance) {
  return {tolerance >= 1 ? -1.0 : (1 - tolerance) * (1 - tolerance),
          (1 + tolerance) * (1 + tolerance)};
}

double growth_of(const std::array<double, 3>& before, const std::array<double, 3>& now) {
  double g = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (before[k] == now[k]) continue;
    if (!(before[k] > 0) || !(now[k] > 0)) return HUGE_VAL;
    g = std::max({g, now[k] / before[k], before[k] / now[k]});
  }
  return g;
}
}  // namespace

double Domain::strain(int f, const std::array<double, 3>& reference) const {
  return strain_of(squared_edge_lengths(f), reference);
}

bool strain_within(const std::array<double, 3>& now, const std::array<double, 3>& reference,
                   double tolerance) {
  // |sqrt(q) - 1| <= t  <=>  (1 - t)^2 <= q <= (1 + t)^2 for the ratio q of squared lengths. The
  // rounding of sqrt and of the bounds is some 1e-16 relative; ratios farther than 1e-12 from a
  // bound are decided by the bounds alone, the rest by strain_of itself.
  if (!(tolerance >= 0)) return false;
  const auto [lo, hi] = ratio_band(tolerance);
  for (int k = 0; k < 3; ++k) {
    if (!(reference[k] > 0)) {
      if (now[k] != reference[k]) return false;
      continue;
    }
    const double q = now[k] / reference[k];
    if (q > lo * (1 + kHair) && q < hi * (1 - kHair)) continue;
    if (q < lo * (1 - kHair) || q > hi * (1 + kHair)) return false;
    return strain_of(now, reference) <= tolerance;
  }
  return true;
}

double strain_headroom(const std::array<double, 3>& now, const std::array<double, 3>& reference,
                       double tolerance) {
  if (!(tolerance >= 0)) return 0;
  const auto [band_lo, band_hi] = ratio_band(tolerance);
  // strain_within's inner bounds, the same doubles.
  const double lo = band_lo > 0 ? band_lo * (1 + kHair) : 0.0, hi = band_hi * (1 - kHair);
  double room = HUGE_VAL;
  for (int k = 0; k < 3; ++k) {
    if (!(reference[k] > 0)) {
      if (now[k] != reference[k]) return 0;
      continue;
    }
    const double q = now[k] / reference[k];
    room = std::min(room, hi / q);
    if (lo > 0) room = std::min(room, q / lo);
  }
  return room;
}

void Domain::update_extent() {
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (auto v : mesh_.vertices()) {
    lo.minimize(mesh_.point(v));
    hi.maximize(mesh_.point(v));
  }
  diagonal_ = mesh_.n_vertices() ? (hi - lo).norm() : 0.0;
}

double Domain::mean_edge_length() const { return dynremesh::mean_edge_length(mesh_); }

std::vector<int> Domain::move_vertices(std::span<const int> vertices,
                                       std::span<const Vec3> positions) {
  if (vertices.size() != positions.size())
    throw InputError("moving D: " + std::to_string(vertices.size()) + " vertices but " +
                     std::to_string(positions.size()) + " positions");
  const int nv = static_cast<int>(mesh_.n_vertices());
  std::vector<char> seen(nv, 0);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= nv)
      throw InputError("moving D: vertex index " + std::to_string(v) + " (entry " +
                       std::to_string(i) + ") is out of range [0, " + std::to_string(nv) + ")");
    if (seen[v]) throw InputError("moving D: vertex " + std::to_string(v) + " is listed twice");
    seen[v] = 1;
    const Vec3& p = positions[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InputError("moving D: the new position of vertex " + std::to_string(v) +
                       " is not finite");
  }
  // Marks, not a sort of every moved vertex's faces: a drag moves thousands of vertices.
  std::vector<char> marked(corners_.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const VertexHandle v(vertices[i]);
    if (mesh_.point(v) == positions[i]) continue;
    mesh_.set_point(v, positions[i]);
    for (int f : vertex_faces_[v.idx()]) marked[f] = 1;
    any = true;
  }
  std::vector<int> changed;
  if (!any) return changed;
  for (int f = 0; f < num_faces(); ++f)
    if (marked[f]) changed.push_back(f);
  if (loaded_lengths_.empty()) loaded_lengths_ = lengths_;
  growth_.resize(corners_.size(), 1.0);
  for (int f : changed) {
    const std::array<double, 3> before = lengths_[f];
    update_face(f);
    growth_[f] = growth_of(before, lengths_[f]);
  }
  update_extent();
  revision_ = new_revision();
  return changed;
}

}  // namespace dynremesh
