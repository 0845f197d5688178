#include "core/bone_slide.h"

#include <cmath>

#include "core/geometry.h"

namespace dynremesh {

namespace {
// Where a link point is on D's skeleton, for matching it against the segments of a walk.
struct SkeletonPlace {
  int vertex = -1;  // the D vertex it sits on, or -1
  EdgeHandle edge;  // else the D edge it lies on
  double t = 0;     // along the edge's first halfedge
};

std::optional<SkeletonPlace> place_of(const Domain& d, const DomainSkeleton& s,
                                      const LinkPoint& lp) {
  SkeletonPlace p;
  p.vertex = domain_vertex_of(d, lp);
  if (p.vertex >= 0) return p;
  auto bp = bone_point_of(d, s, lp);
  if (!bp) return std::nullopt;
  const Mesh& m = d.mesh();
  p.edge = m.edge_handle(bp->h);
  p.t = m.halfedge_handle(p.edge, 0) == bp->h ? bp->t : 1.0 - bp->t;
  return p;
}

// The arc length at which `p` lies on segment `seg` of a walk (beyond the segment's start).
std::optional<double> arc_on(const Mesh& m, const BoneSegment& seg, const SkeletonPlace& p) {
  const double len = m.calc_edge_length(seg.h);
  if (p.vertex >= 0) {
    if (p.vertex == m.to_vertex_handle(seg.h).idx()) return seg.arc_start + len * (1.0 - seg.t0);
    return std::nullopt;
  }
  if (p.edge != m.edge_handle(seg.h)) return std::nullopt;
  const double t = m.halfedge_handle(p.edge, 0) == seg.h ? p.t : 1.0 - p.t;
  if (t <= seg.t0) return std::nullopt;
  return seg.arc_start + len * (t - seg.t0);
}

struct Hit {
  std::vector<BoneSegment> path;
  double arc = 0;
};

// The walks from `start` that reach `target` before meeting `other`, one per direction.
std::vector<Hit> reach(const Domain& d, const DomainSkeleton& s, const BonePoint& start,
                       const SkeletonPlace& target, const std::optional<SkeletonPlace>& other) {
  const Mesh& m = d.mesh();
  std::vector<Hit> hits;
  for (auto dir : walk_directions(d, s, start)) {
    double arc = 0;
    bool blocked = false;
    auto path = walk_bones(d, s, start, dir, [&](const BoneSegment& seg) {
      auto at = arc_on(m, seg, target);
      auto at_other = other ? arc_on(m, seg, *other) : std::nullopt;
      if (at_other && (!at || *at_other < *at)) return blocked = true;
      if (at) arc = *at;
      return at.has_value();
    });
    if (path && !blocked) hits.push_back({std::move(*path), arc});
  }
  return hits;
}

// Of several walks reaching the same vertex (a loop), the one leaving closest to its direction.
const Hit* best_hit(const Domain& d, const std::vector<Hit>& hits, const Vec3& from,
                    const Vec3& to) {
  const Hit* best = nullptr;
  double best_cos = -2;
  const Vec3 dir = (to - from).normalized();
  for (const auto& h : hits) {
    const Mesh& m = d.mesh();
    const Vec3 e =
        (m.point(m.to_vertex_handle(h.path[0].h)) - m.point(m.from_vertex_handle(h.path[0].h)))
            .normalized();
    const double c = OpenMesh::dot(e, dir);
    if (c > best_cos) best_cos = c, best = &h;
  }
  return best;
}
}  // namespace

BonePoint point_along(const Domain& d, const std::vector<BoneSegment>& path, double distance) {
  const Mesh& m = d.mesh();
  for (std::size_t i = 0; i < path.size(); ++i) {
    const BoneSegment& seg = path[i];
    const double len = m.calc_edge_length(seg.h);
    const double end = seg.arc_start + len * (seg.t1 - seg.t0);
    if (distance <= end || i + 1 == path.size()) {
      const double t = len > 0 ? seg.t0 + (distance - seg.arc_start) / len : seg.t0;
      return BonePoint{seg.h, std::clamp(t, seg.t0, seg.t1)};
    }
  }
  return BonePoint{HalfedgeHandle(), 0.0};
}

std::optional<double> bone_chord_deviation(const Domain& d, const DomainSkeleton& s,
                                           const LinkPoint& a, const LinkPoint& b) {
  auto start = bone_point_of(d, s, a);
  auto pb = place_of(d, s, b);
  if (!start || !start->h.is_valid() || !pb) return std::nullopt;
  const Vec3 p = lift(d, a), q = lift(d, b);
  const auto hits = reach(d, s, *start, *pb, std::nullopt);
  const Hit* hit = best_hit(d, hits, p, q);
  if (!hit) return std::nullopt;
  const Mesh& m = d.mesh();
  double worst = 0;
  for (std::size_t i = 0; i + 1 < hit->path.size(); ++i)  // every segment ends at a D vertex
    worst = std::max(worst, distance_to_segment(m.point(m.to_vertex_handle(hit->path[i].h)), p, q));
  return worst;
}

std::optional<BoneSlide> bone_slide(const Domain& d, const DomainSkeleton& s, const LinkPoint& at,
                                    const LinkPoint& a, const LinkPoint& b, double wa, double wb) {
  auto start = bone_point_of(d, s, at);
  auto pa = place_of(d, s, a), pb = place_of(d, s, b);
  if (!start || !start->h.is_valid() || !pa || !pb) return std::nullopt;
  const Vec3 p = lift(d, at), qa = lift(d, a), qb = lift(d, b);
  const double tiny = 1e-12 * d.bbox_diagonal();
  const bool a_here = (qa - p).norm() <= tiny, b_here = (qb - p).norm() <= tiny;
  if (a_here && b_here) return std::nullopt;
  const auto hits_a =
      a_here ? std::vector<Hit>{} : reach(d, s, *start, *pa, b_here ? std::nullopt : pb);
  const auto hits_b =
      b_here ? std::vector<Hit>{} : reach(d, s, *start, *pb, a_here ? std::nullopt : pa);
  const Hit* ha = a_here ? nullptr : best_hit(d, hits_a, p, qa);
  const Hit* hb = b_here ? nullptr : best_hit(d, hits_b, p, qb);
  if ((!a_here && !ha) || (!b_here && !hb)) return std::nullopt;
  if (ha && hb && ha->path[0].h == hb->path[0].h) return std::nullopt;  // both ahead: not between
  // 1D coordinates: a at -sa, b at +sb; the weighted mean is where the umbrella points.
  const double sa = ha ? ha->arc : 0.0, sb = hb ? hb->arc : 0.0;
  const double x = (wb * sb - wa * sa) / (wa + wb);
  if (x > 0 && hb) return BoneSlide{hb->path, x};
  if (x < 0 && ha) return BoneSlide{ha->path, -x};
  return std::nullopt;
}

}  // namespace dynremesh
