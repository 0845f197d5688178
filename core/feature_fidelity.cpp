#include "core/feature_fidelity.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <vector>

#include "core/feature_detection.h"
#include "core/geometry.h"

namespace dynremesh {

namespace {
struct Segment {
  Vec3 a, b;
};

double distance_to_segment(const Vec3& p, const Segment& s) {
  return dynremesh::distance_to_segment(p, s.a, s.b);
}

struct FeatureSegment : Segment {
  bool on_fold = false;  // an edge of a fold face (fold_faces)
};

std::vector<FeatureSegment> feature_segments(const Mesh& m, double angle,
                                             const std::vector<bool>& folds = {}) {
  std::vector<FeatureSegment> out;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || dihedral_angle_degrees(m, e) <= angle) continue;
    const auto h = m.halfedge_handle(e, 0);
    FeatureSegment s{{m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h))}};
    for (auto g : {m.face_handle(h), m.opposite_face_handle(h)})
      s.on_fold = s.on_fold || (g.is_valid() && !folds.empty() && folds[g.idx()]);
    out.push_back(s);
  }
  return out;
}

double face_area(const Mesh& m, FaceHandle f) {
  const auto c = face_corners(m, f);
  return triangle_area(c[0], c[1], c[2]);
}

// A uniform grid over segments: which segments pass near a cell.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<FeatureSegment>& segments, double cell)
      : segs_(segments), cell_(cell) {
    std::vector<std::size_t> keys;
    for (std::size_t i = 0; i < segs_.size(); ++i) {
      keys.clear();
      tube_cells(segs_[i], keys);
      for (std::size_t key : keys) cells_[key].push_back(i);
    }
  }
  // The distance from p to the nearest segment if one lies within the cell size of p (exact up to
  // that radius: a segment's point q that near lies in a cell next to p's, and every cell the
  // segment passes through holds it), else infinity.
  double nearest_nearby(const Vec3& p) const {
    double best = std::numeric_limits<double>::infinity();
    const auto k = key_of(p);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find(hash({k[0] + dx, k[1] + dy, k[2] + dz}));
          if (it == cells_.end()) continue;
          for (std::size_t i : it->second) best = std::min(best, distance_to_segment(p, segs_[i]));
        }
    return best <= cell_ ? best : std::numeric_limits<double>::infinity();
  }

 private:
  std::array<long, 3> key_of(const Vec3& p) const {
    return {long(std::floor(p[0] / cell_)), long(std::floor(p[1] / cell_)),
            long(std::floor(p[2] / cell_))};
  }
  // The cells within one cell of points of s at most half a cell apart (ends included), deduped
  // into `out`: every point of s is within half a cell of such a point, so every cell s passes
  // through is among them. A tube, not the segment's bounding box: a coarse result's creases
  // span tens of cells per axis, and filling their boxes (tens of thousands of cells each) was
  // most of `dynremesh simplify`'s run on bunny at 300 faces.
  void tube_cells(const Segment& s, std::vector<std::size_t>& out) const {
    const int n = std::max(1, int(std::ceil((s.b - s.a).norm() / (0.5 * cell_))));
    for (int i = 0; i <= n; ++i) {
      const auto k = key_of(s.a + (s.b - s.a) * (double(i) / n));
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -1; dz <= 1; ++dz) out.push_back(hash({k[0] + dx, k[1] + dy, k[2] + dz}));
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
  static std::size_t hash(const std::array<long, 3>& k) {
    return std::size_t(k[0]) * 73856093u ^ std::size_t(k[1]) * 19349663u ^
           std::size_t(k[2]) * 83492791u;
  }
  const std::vector<FeatureSegment>& segs_;
  double cell_;
  // Hash collisions only add candidates; distances are always computed exactly.
  std::unordered_map<std::size_t, std::vector<std::size_t>> cells_;
};
}  // namespace

std::vector<bool> fold_faces(const Mesh& m, double fold_angle) {
  std::vector<bool> fold(m.n_faces(), false);
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || m.is_boundary(e) || dihedral_angle_degrees(m, e) <= fold_angle)
      continue;
    const auto h = m.halfedge_handle(e, 0);
    const FaceHandle f = m.face_handle(h), g = m.opposite_face_handle(h);
    fold[(face_area(m, f) <= face_area(m, g) ? f : g).idx()] = true;
  }
  return fold;
}

FeatureFidelity feature_fidelity(const Mesh& original, const Mesh& result, double feature_angle,
                                 double bbox_diagonal) {
  FeatureFidelity r;
  r.feature_angle = feature_angle;
  const std::vector<bool> folds = fold_faces(original);
  r.fold_faces = std::size_t(std::count(folds.begin(), folds.end(), true));
  const auto reference = feature_segments(original, feature_angle, folds);
  const auto kept = feature_segments(result, feature_angle / 2);
  r.original_feature_edges = reference.size();
  r.result_feature_edges = kept.size();
  if (reference.empty() || !(bbox_diagonal > 0)) return r;
  const double step = bbox_diagonal / 1000, tolerance = bbox_diagonal / 1000;
  const SegmentGrid grid(kept, 2 * tolerance);
  double worst = 0;
  for (const auto& s : reference) {
    const int n = std::max(1, int(std::ceil((s.b - s.a).norm() / step)));
    for (int i = 0; i < n; ++i) {
      const Vec3 p = s.a + (s.b - s.a) * ((i + 0.5) / n);
      ++r.samples;
      r.fold_samples += s.on_fold;
      double nearest = grid.nearest_nearby(p);
      if (nearest > tolerance) {
        ++r.missed;
        r.fold_missed += s.on_fold;
        for (const auto& k : kept) nearest = std::min(nearest, distance_to_segment(p, k));
        spdlog::trace("feature sample missed at ({}, {}, {}): {:.3g} from the result's creases",
                      p[0], p[1], p[2], nearest);
      }
      worst = std::max(worst, nearest);
    }
  }
  r.percent_missed = 100.0 * double(r.missed) / double(r.samples);
  if (r.samples > r.fold_samples)
    r.percent_missed_off_folds =
        100.0 * double(r.missed - r.fold_missed) / double(r.samples - r.fold_samples);
  if (std::isfinite(worst)) r.max_distance = worst;  // unset: the result has no feature edge

  return r;
}

}  // namespace dynremesh
