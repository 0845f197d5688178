#include "core/relaxation.h"

#include <algorithm>
#include <cmath>

namespace dynremesh {

bool faces_like_domain(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& na, const Vec3& nb,
                       const Vec3& nc) {
  const Vec3 n = triangle_normal_unnormalized(a, b, c);
  if (!(n.norm() > 1e-14 * (a - b).sqrnorm())) return false;
  // Against each corner's domain normal, not just their mean: a triangle that opposes D anywhere
  // under its corners is what the quality report counts as a fold-over.
  return OpenMesh::dot(n, na) > 0 && OpenMesh::dot(n, nb) > 0 && OpenMesh::dot(n, nc) > 0;
}

bool faces_like_domain(const RemeshContext& ctx, const Vec3& a, const Vec3& b, const Vec3& c,
                       VertexHandle va, VertexHandle vb, VertexHandle vc) {
  if (!ctx.strict_fold_test) {
    const Vec3 mean = ctx.domain_normal(va) + ctx.domain_normal(vb) + ctx.domain_normal(vc);
    return faces_like_domain(a, b, c, mean, mean, mean);
  }
  return faces_like_domain(a, b, c, ctx.domain_normal(va), ctx.domain_normal(vb),
                           ctx.domain_normal(vc));
}

namespace {

// A face of v's 1-ring seen from v: the other two corners in the face's (counter-clockwise) order.
struct RingFace {
  FaceHandle face;
  VertexHandle a, b;
  Vec2 pa, pb;
};

struct RingInParam {
  Vec2 p;
  std::vector<RingFace> faces;
  std::vector<VertexHandle> neighbors;
  std::vector<Vec2> neighbor_uv;
};

bool map_ring(const RemeshContext& ctx, const LocalParam& param, VertexHandle v, RingInParam& r) {
  auto pv = param.map(ctx.domain, ctx.link_of(v));
  if (!pv) return false;
  r.p = *pv;
  for (auto n : ctx.mesh.vv_range(v)) {
    auto pn = param.map(ctx.domain, ctx.link_of(n));
    if (!pn) return false;
    r.neighbors.push_back(n);
    r.neighbor_uv.push_back(*pn);
  }
  auto uv_of = [&](VertexHandle n) {
    for (std::size_t i = 0; i < r.neighbors.size(); ++i)
      if (r.neighbors[i] == n) return r.neighbor_uv[i];
    return r.p;
  };
  for (auto h : ctx.mesh.voh_range(v)) {
    if (ctx.mesh.is_boundary(h)) continue;
    const auto a = ctx.mesh.to_vertex_handle(h);
    const auto b = ctx.mesh.to_vertex_handle(ctx.mesh.next_halfedge_handle(h));
    r.faces.push_back({ctx.mesh.face_handle(h), a, b, uv_of(a), uv_of(b)});
  }
  return true;
}

std::vector<int> required_faces(const RemeshContext& ctx, VertexHandle v,
                                const std::vector<int>& start) {
  std::vector<int> req(start);
  ctx.coverage.ring_faces(v, req);
  std::sort(req.begin(), req.end());
  req.erase(std::unique(req.begin(), req.end()), req.end());
  return req;
}

double ring_area_of_m(const Mesh& m, VertexHandle v) {
  double sum = 0;
  for (auto h : m.voh_range(v)) {
    if (m.is_boundary(h)) continue;
    const Vec3& a = m.point(v);
    const Vec3& b = m.point(m.to_vertex_handle(h));
    const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    sum += triangle_area(a, b, c);
  }
  return sum;
}

// The weight of neighbour n (thesis 3.1, Fig. 3.3): the 3D area of D covered by n's 1-ring.
// AreaRatio divides it by the area of n's 1-ring in M: 1 where M samples D faithfully (so the
// umbrella is uniform there and shapes triangles best), above 1 where M's triangles skip over a
// feature of D, pulling vertices towards the surface they miss.
double neighbor_weight(const RemeshContext& ctx, VertexHandle n) {
  switch (ctx.params.weights) {
    case RelaxationWeights::Uniform:
      return 1.0;
    case RelaxationWeights::CoveredArea:
      return ctx.coverage.ring_area(n);
    case RelaxationWeights::AreaRatio: {
      const double m_area = ring_area_of_m(ctx.mesh, n);
      const double d_area = ctx.coverage.ring_area(n);
      return m_area > 0 && d_area > 0 ? std::max(1.0, d_area / m_area) : 1.0;
    }
  }
  return 1.0;
}

// The umbrella vector U(p) (thesis 3.1) over the given neighbours.
Vec2 umbrella(const RemeshContext& ctx, const RingInParam& r,
              const std::vector<std::size_t>& which) {
  Vec2 sum(0, 0);
  double total = 0;
  for (std::size_t i : which) {
    const auto n = r.neighbors[i];
    double w = neighbor_weight(ctx, n);
    if (ctx.params.density) w *= ctx.params.density(ctx.link_of(n));
    sum += (r.neighbor_uv[i] - r.p) * w;
    total += w;
  }
  if (!(total > 0)) {  // all weights vanish (e.g. freshly split): fall back to uniform
    sum = Vec2(0, 0);
    for (std::size_t i : which) sum += r.neighbor_uv[i] - r.p;
    return which.empty() ? sum : Vec2(sum / static_cast<double>(which.size()));
  }
  return sum / total;
}

bool keeps_kernel(const RingInParam& r, const Vec2& q) {
  for (const auto& f : r.faces) {
    const double before = orient2d(r.p, f.pa, f.pb);
    const double after = orient2d(q, f.pa, f.pb);
    if (!(after > 0) && !(before <= 0 && after >= before)) return false;
  }
  return true;
}

bool keeps_orientation_3d(const RemeshContext& ctx, VertexHandle v, const Vec3& pos,
                          const Vec3& normal_at_pos, const RingInParam& r) {
  for (const auto& f : r.faces) {
    const Vec3& a = ctx.mesh.point(f.a);
    const Vec3& b = ctx.mesh.point(f.b);
    if (!faces_like_domain(pos, a, b, normal_at_pos, ctx.domain_normal(f.a),
                           ctx.domain_normal(f.b))) {
      // Tolerate a face that was already bad (e.g. degenerate because a split vertex still sits on
      // its parent) as long as the move does not make it worse: otherwise one stuck neighbour
      // would freeze its whole 1-ring.
      const Vec3& p0 = ctx.mesh.point(v);
      const Vec3 ref = ctx.domain_normal(v) + ctx.domain_normal(f.a) + ctx.domain_normal(f.b);
      const double before = OpenMesh::dot(triangle_normal_unnormalized(p0, a, b), ref);
      const double after = OpenMesh::dot(triangle_normal_unnormalized(pos, a, b), ref);
      if (!(before <= 0 && after >= before)) return false;
    }
  }
  return true;
}

// The neighbours a boundary vertex relaxes towards: its two neighbours along M's boundary.
std::vector<std::size_t> boundary_neighbors(const RemeshContext& ctx, VertexHandle v,
                                            const RingInParam& r) {
  std::vector<std::size_t> which;
  for (std::size_t i = 0; i < r.neighbors.size(); ++i) {
    const auto h = ctx.mesh.find_halfedge(v, r.neighbors[i]);
    if (h.is_valid() && ctx.mesh.is_boundary(ctx.mesh.edge_handle(h))) which.push_back(i);
  }
  return which;
}

struct Candidate {
  LinkPoint link;
  Vec3 position;
  Vec2 uv;
};

std::optional<Candidate> find_move(RemeshContext& ctx, const LocalParam& param, VertexHandle v,
                                   const RingInParam& r, bool on_boundary) {
  std::vector<std::size_t> which;
  if (on_boundary) {
    which = boundary_neighbors(ctx, v, r);
    if (which.size() != 2) return std::nullopt;
  } else {
    for (std::size_t i = 0; i < r.neighbors.size(); ++i) which.push_back(i);
  }
  const Vec2 u = umbrella(ctx, r, which);
  double t = ctx.params.lambda;
  for (int attempt = 0; attempt <= ctx.params.max_step_halvings; ++attempt, t *= 0.5) {
    Vec2 q = r.p + u * t;
    if (on_boundary) {
      auto snapped = param.closest_on_domain_boundary(ctx.domain, q);
      if (!snapped) return std::nullopt;
      q = *snapped;
    }
    if (!keeps_kernel(r, q)) continue;
    auto lp = param.locate(ctx.domain, q);
    if (!lp) continue;
    const Vec3 pos = lift(ctx.domain, *lp);
    if (!keeps_orientation_3d(ctx, v, pos, ctx.domain.normal(lp->face), r)) continue;
    return Candidate{*lp, pos, q};
  }
  return std::nullopt;
}

// Measures C(Delta) of the moved 1-ring. Returns false when the local domain does not cover it.
bool measure_ring(const RemeshContext& ctx, const LocalParam& param, const RingInParam& r,
                  const Vec2& q, std::vector<std::pair<FaceHandle, Coverage>>& out) {
  bool complete = true;
  for (const auto& f : r.faces) {
    const Vec2 tri[3] = {q, f.pa, f.pb};
    Coverage c;
    if (measure_coverage(ctx.domain, param, tri, c) < 1.0 - 1e-6) complete = false;
    out.emplace_back(f.face, std::move(c));
  }
  return complete;
}

}  // namespace

RelaxOutcome relax_vertex(RemeshContext& ctx, VertexHandle v) {
  if (ctx.mesh.status(v).deleted() || ctx.mesh.is_isolated(v)) return RelaxOutcome::Unmoved;
  const bool on_boundary = ctx.mesh.is_boundary(v);
  const std::vector<int> start = faces_containing(ctx.domain, ctx.link_of(v));
  const std::vector<int> required = required_faces(ctx, v, start);
  std::vector<LinkPoint> points;
  for (auto n : ctx.mesh.vv_range(v)) points.push_back(ctx.link_of(n));

  // Two attempts: if the moved 1-ring reaches beyond the cached local domain, grow it once.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const auto misses_before = ctx.cache.stats().misses;
    const LocalParam* param =
        ctx.cache.get(v, ctx.mesh.point(v), start, required, points, /*force_rebuild=*/attempt > 0);
    if (!param) {
      ++ctx.counts.skipped_vertices;
      return RelaxOutcome::Skipped;
    }
    const bool fresh = ctx.cache.stats().misses != misses_before;
    RingInParam ring;
    if (!map_ring(ctx, *param, v, ring)) {
      if (!fresh) continue;
      ++ctx.counts.skipped_vertices;
      return RelaxOutcome::Skipped;
    }
    auto move = find_move(ctx, *param, v, ring, on_boundary);
    if (!move) {
      ++ctx.counts.vetoed_moves;
      return RelaxOutcome::Vetoed;
    }
    std::vector<std::pair<FaceHandle, Coverage>> coverage;
    if (!measure_ring(ctx, *param, ring, move->uv, coverage) && attempt == 0) continue;
    const double distance = (move->position - ctx.mesh.point(v)).norm();
    if (distance == 0) return RelaxOutcome::Unmoved;
    ctx.coverage.set_pending(std::move(coverage));
    if (!ctx.dynamic.move(v, move->link, move->position, param)) {
      ctx.coverage.set_pending({});
      ++ctx.counts.vetoed_moves;
      return RelaxOutcome::Vetoed;
    }
    ++ctx.counts.moves;
    ctx.max_relaxation = std::max(ctx.max_relaxation, distance);
    return RelaxOutcome::Moved;
  }
  ++ctx.counts.skipped_vertices;
  return RelaxOutcome::Skipped;
}

}  // namespace dynremesh
