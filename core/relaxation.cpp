#include "core/relaxation.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>

#include "core/bone_slide.h"
#include "core/crease_chord.h"
#include "core/fold_split.h"
#include "core/sizing_field.h"
#include "core/skeleton.h"

namespace dynremesh {

bool agrees_with_domain(const Domain& d, const LinkPoint& lp, const Vec3& n) {
  constexpr double kZero = 1e-12;
  const auto& b = lp.bary;
  if (b[0] > kZero && b[1] > kZero && b[2] > kZero) return OpenMesh::dot(n, d.normal(lp.face)) > 0;
  const int v = domain_vertex_of(d, lp);
  if (v >= 0) {
    for (int f : d.vertex_faces(v))
      if (OpenMesh::dot(n, d.normal(f)) > 0) return true;
    return false;
  }
  if (OpenMesh::dot(n, d.normal(lp.face)) > 0) return true;
  for (int k = 0; k < 3; ++k) {
    if (b[(k + 2) % 3] > kZero) continue;  // the edge (k, k+1) is opposite corner k+2
    const int across = d.neighbor(lp.face, k);
    if (across >= 0 && OpenMesh::dot(n, d.normal(across)) > 0) return true;
  }
  return false;
}

bool faces_like_domain(const Domain& d, const Vec3& a, const Vec3& b, const Vec3& c,
                       const LinkPoint& la, const LinkPoint& lb, const LinkPoint& lc) {
  const Vec3 n = triangle_normal_unnormalized(a, b, c);
  if (!(n.norm() > 1e-14 * (a - b).sqrnorm())) return false;
  // Against D under each corner, not just their mean: a triangle that opposes D anywhere under
  // its corners is what the quality report counts as a fold-over.
  return agrees_with_domain(d, la, n) && agrees_with_domain(d, lb, n) &&
         agrees_with_domain(d, lc, n);
}

bool faces_like_domain(const RemeshContext& ctx, const Vec3& a, const Vec3& b, const Vec3& c,
                       VertexHandle va, VertexHandle vb, VertexHandle vc) {
  if (!ctx.strict_fold_test) {
    const Vec3 mean = ctx.domain_normal(va) + ctx.domain_normal(vb) + ctx.domain_normal(vc);
    const Vec3 n = triangle_normal_unnormalized(a, b, c);
    return n.norm() > 1e-14 * (a - b).sqrnorm() && OpenMesh::dot(n, mean) > 0;
  }
  return faces_like_domain(ctx.domain, a, b, c, ctx.link_of(va), ctx.link_of(vb), ctx.link_of(vc));
}

namespace {

// A face of v's 1-ring seen from v: the other two corners in the face's (counter-clockwise) order.
struct RingFace {
  FaceHandle face;
  VertexHandle a, b;
  Vec2 pa, pb;
};

// Inline storage throughout: one of these is built for every vertex move.
template <typename T>
using RingList = boost::container::small_vector<T, 12>;

struct RingInParam {
  Vec2 p;
  RingList<RingFace> faces;
  RingList<VertexHandle> neighbors;
  RingList<Vec2> neighbor_uv;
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

using RequiredFaces = boost::container::small_vector<int, 48>;

RequiredFaces required_faces(const RemeshContext& ctx, VertexHandle v, const FaceList& start) {
  RequiredFaces req(start.begin(), start.end());
  ctx.coverage.ring_faces(v, req);
  std::sort(req.begin(), req.end());
  req.erase(std::unique(req.begin(), req.end()), req.end());
  return req;
}

// What v's cached map must hold (thesis 3.1): D_L^v (the faces holding v's link point), C(Delta)
// of v's ring, and a face holding each neighbour's link point.
struct MapRequest {
  FaceList start;
  RequiredFaces required;
  RingList<LinkPoint> points;

  MapRequest(const RemeshContext& ctx, VertexHandle v)
      : start(faces_containing(ctx.domain, ctx.link_of(v))),
        required(required_faces(ctx, v, start)) {
    for (auto n : ctx.mesh.vv_range(v)) points.push_back(ctx.link_of(n));
  }
  // v's map from the cache (built, or with `rebuild` grown, when none serves), its work counted
  // into `stats`; nullptr when none could be built.
  const LocalParam* get(const RemeshContext& ctx, VertexHandle v, bool rebuild,
                        ParamCacheStats& stats) const {
    return ctx.cache.get(v, ctx.mesh.point(v), {start.data(), start.size()},
                         {required.data(), required.size()}, {points.data(), points.size()},
                         rebuild, stats);
  }
};

// The areas of v's 1-ring: M's triangles in 3D, and the D area they cover (the coverage store's
// ring_area, summed in the same order), in one walk around v. AreaRatio weighs every neighbour
// by both; a second walk for the covered area cost 1.7 % of a remesh's instructions (bunny).
struct RingAreas {
  double m = 0, d = 0;
};

RingAreas ring_areas(const RemeshContext& ctx, VertexHandle v) {
  const Mesh& m = ctx.mesh;
  RingAreas sum;
  for (auto h : m.voh_range(v)) {
    if (m.is_boundary(h)) continue;
    const Vec3& a = m.point(v);
    const Vec3& b = m.point(m.to_vertex_handle(h));
    const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
    sum.m += triangle_area(a, b, c);
    sum.d += ctx.coverage.area(m.face_handle(h));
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
      const auto [m_area, d_area] = ring_areas(ctx, n);
      return m_area > 0 && d_area > 0 ? std::max(1.0, d_area / m_area) : 1.0;
    }
  }
  return 1.0;
}

// Density ~ 1 / L^2 of a sizing field, relative to the global target (1 where L = T).
double sizing_density(const RemeshContext& ctx, VertexHandle n) {
  const double s = band_scale(ctx.params, ctx.domain, ctx.link_of(n));
  return 1.0 / (s * s);
}

// The umbrella vector U(p) (thesis 3.1) over the given neighbours.
Vec2 umbrella(const RemeshContext& ctx, const RingInParam& r, std::span<const std::size_t> which) {
  Vec2 sum(0, 0);
  double total = 0;
  for (std::size_t i : which) {
    const auto n = r.neighbors[i];
    double w = neighbor_weight(ctx, n);
    if (ctx.params.density) w *= ctx.params.density(ctx.link_of(n));
    if (ctx.params.sizing) w *= sizing_density(ctx, n);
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
                          const LinkPoint& at, const RingInParam& r) {
  // A move never lands on a neighbour (merging vertices is a collapse's business). The tolerance
  // for faces that were bad already (below) would otherwise accept it: on block.obj two bone
  // vertices whose ring faces lay flat along a crease slid onto the same point of D, leaving a
  // zero-length edge and two zero-area faces in the result.
  const double apart = 1e-9 * ctx.domain.bbox_diagonal();
  for (const auto& f : r.faces) {
    const Vec3& a = ctx.mesh.point(f.a);
    const Vec3& b = ctx.mesh.point(f.b);
    if ((pos - a).norm() <= apart || (pos - b).norm() <= apart) return false;
    if (!faces_like_domain(ctx.domain, pos, a, b, at, ctx.link_of(f.a), ctx.link_of(f.b))) {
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

struct Candidate {
  LinkPoint link;
  Vec3 position;
  Vec2 uv;
};

// Tests a candidate position: inside the kernel of the 1-ring in the plane, and folding no
// triangle of M in 3D.
std::optional<Candidate> accept(const RemeshContext& ctx, VertexHandle v, const RingInParam& r,
                                const LinkPoint& lp, const Vec2& q) {
  if (!keeps_kernel(r, q)) return std::nullopt;
  const Vec3 pos = lift(ctx.domain, lp);
  if (!keeps_orientation_3d(ctx, v, pos, lp, r)) return std::nullopt;
  return Candidate{lp, pos, q};
}

// A free vertex: the 2D umbrella in its local parameterization, halved while it folds.
std::optional<Candidate> find_free_move(const RemeshContext& ctx, const LocalParam& param,
                                        VertexHandle v, const RingInParam& r) {
  RingList<std::size_t> which;
  for (std::size_t i = 0; i < r.neighbors.size(); ++i) which.push_back(i);
  const Vec2 u = umbrella(ctx, r, {which.data(), which.size()});
  double t = ctx.params.lambda;
  for (int attempt = 0; attempt <= ctx.params.max_step_halvings; ++attempt, t *= 0.5) {
    const Vec2 q = r.p + u * t;
    auto lp = param.locate(ctx.domain, q);
    if (!lp) continue;
    if (auto c = accept(ctx, v, r, *lp, q)) return c;
  }
  return std::nullopt;
}

double density_at(const RemeshContext& ctx, VertexHandle n) {
  double w = ctx.params.density ? ctx.params.density(ctx.link_of(n)) : 1.0;
  if (ctx.params.sizing) w *= sizing_density(ctx, n);
  return w;
}

// Whether moving bone vertex v to lp keeps its bone edges to a and b within the chord tolerance
// on creases, or at least cutting their crease no more than they did (crease_chord.h).
bool keeps_crease_chords(const RemeshContext& ctx, VertexHandle v, const LinkPoint& lp,
                         VertexHandle a, VertexHandle b) {
  for (VertexHandle n : {a, b}) {
    if (!n.is_valid()) continue;
    const auto h = ctx.mesh.find_halfedge(v, n);
    if (!h.is_valid() || ctx.mesh.is_boundary(ctx.mesh.edge_handle(h))) continue;
    const auto after = crease_chord_excess(ctx, lp, ctx.link_of(n));
    if (!after || *after <= 0) continue;
    const auto before = crease_chord_excess(ctx, ctx.link_of(v), ctx.link_of(n));
    if (!before || *after > *before) return false;
  }
  return true;
}

// A bone vertex (thesis 3.3.3): the 1D umbrella along D's bones (bone_slide.h), halved while it
// folds or lets a bone edge cut its crease.
std::optional<Candidate> find_bone_move(const RemeshContext& ctx, const LocalParam& param,
                                        VertexHandle v, const RingInParam& r) {
  const auto [a, b] = ctx.skeleton->bone_neighbors(v);
  if (!a.is_valid()) return std::nullopt;
  auto slide = bone_slide(ctx.domain, ctx.skeleton->domain_skeleton(), ctx.link_of(v),
                          ctx.link_of(a), ctx.link_of(b), density_at(ctx, a), density_at(ctx, b));
  if (!slide) return std::nullopt;
  double t = ctx.params.lambda;
  for (int attempt = 0; attempt <= ctx.params.max_step_halvings; ++attempt, t *= 0.5) {
    const BonePoint bp = point_along(ctx.domain, slide->path, slide->distance * t);
    const LinkPoint lp = link_on_edge(ctx.domain, bp.h, bp.t);
    if (!keeps_crease_chords(ctx, v, lp, a, b)) continue;
    auto q = param.map(ctx.domain, lp);
    if (!q) continue;
    if (auto c = accept(ctx, v, r, lp, *q)) return c;
  }
  return std::nullopt;
}

// Measures C(Delta) of the moved 1-ring. Returns false when the local domain does not cover it.
bool measure_ring(const RemeshContext& ctx, const LocalParam& param, const RingInParam& r,
                  const Vec2& q, PlannedMove::RingCoverage& out) {
  std::array<double, 4> box = {q.x(), q.y(), q.x(), q.y()};
  for (const auto& f : r.faces)
    for (const Vec2& p : {f.pa, f.pb})
      box = {std::min(box[0], p.x()), std::min(box[1], p.y()), std::max(box[2], p.x()),
             std::max(box[3], p.y())};
  thread_local CoverageCandidates near;  // one search of the map for the whole ring
  near.find(param, box);
  // Each overlap reads its D face's area, scattered over D's arrays: fetching them all now lets
  // the misses overlap instead of each waiting behind the clipping before it.
  const double* areas = ctx.domain.areas().data();
  for (int i : near.faces) __builtin_prefetch(areas + param.domain_face(i));
  bool complete = true;
  for (const auto& f : r.faces) {
    const Vec2 tri[3] = {q, f.pa, f.pb};
    Coverage c;
    if (measure_coverage(ctx.domain, param, tri, near, c) < 1.0 - 1e-6) complete = false;
    out.emplace_back(f.face, std::move(c));
  }
  return complete;
}

}  // namespace

namespace {
// Whether the move makes a triangle of the ring that cannot follow D (fold_split.h) out of one
// that could: the per-corner fold test lets a vertex slide around a rim thinner than L until its
// triangle bridges both sheets. A triangle that could not follow D before may stay so (its
// vertices would freeze otherwise; the split pass refines it).
bool makes_unfollowing_triangle(const RemeshContext& ctx, const Candidate& move,
                                const RingInParam& ring, const PlannedMove::RingCoverage& after) {
  if (!ctx.follows_thin_parts()) return false;
  for (std::size_t i = 0; i < ring.faces.size() && i < after.size(); ++i) {
    const auto& covered = after[i].second.faces;
    const RingFace& f = ring.faces[i];
    if (cannot_follow_domain(ctx, move.position, ctx.mesh.point(f.a), ctx.mesh.point(f.b),
                             {covered.data(), covered.size()}) &&
        !cannot_follow_domain(ctx, f.face))
      return true;
  }
  return false;
}

using MoveFinder = std::function<std::optional<Candidate>(const LocalParam&, const RingInParam&)>;

// One move of v in `param` worked out: the 1-ring in the plane, the move `find` proposes, C(Delta)
// of the moved ring. Reads M, D and the link only. Retry: try again in a rebuilt map (the ring
// does not map into a cached map, or the moved ring leaves it and `may_retry`).
PlannedMove plan_in(const RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                    const MoveFinder& find, bool fresh, bool may_retry) {
  PlannedMove plan;
  plan.vertex = v;
  RingInParam ring;
  if (!map_ring(ctx, param, v, ring)) {
    plan.kind = fresh ? PlannedMove::Kind::Skipped : PlannedMove::Kind::Retry;
    return plan;
  }
  auto move = find(param, ring);
  if (!move) {
    plan.kind = PlannedMove::Kind::Vetoed;
    return plan;
  }
  if (!measure_ring(ctx, param, ring, move->uv, plan.coverage) && may_retry) {
    plan.kind = PlannedMove::Kind::Retry;
    return plan;
  }
  plan.distance = (move->position - ctx.mesh.point(v)).norm();
  if (plan.distance == 0) return plan;  // Unmoved
  if (makes_unfollowing_triangle(ctx, *move, ring, plan.coverage)) {
    plan.kind = PlannedMove::Kind::Vetoed;
    return plan;
  }
  plan.kind = PlannedMove::Kind::Move;
  plan.link = move->link;
  plan.position = move->position;
  plan.param = &param;
  return plan;
}

// The move of a plan through Dynamic, with its counts; nullopt for Retry.
std::optional<RelaxOutcome> make(RemeshContext& ctx, PlannedMove& plan) {
  switch (plan.kind) {
    case PlannedMove::Kind::Retry:
      return std::nullopt;
    case PlannedMove::Kind::Skipped:
      ++ctx.counts.skipped_vertices;
      return RelaxOutcome::Skipped;
    case PlannedMove::Kind::Vetoed:
      ++ctx.counts.vetoed_moves;
      return RelaxOutcome::Vetoed;
    case PlannedMove::Kind::Unmoved:
      return RelaxOutcome::Unmoved;
    case PlannedMove::Kind::Move:
      break;
  }
  ctx.coverage.set_pending({plan.coverage.data(), plan.coverage.size()});
  if (!ctx.dynamic.move(plan.vertex, plan.link, plan.position, plan.param)) {
    ctx.coverage.set_pending({});
    ++ctx.counts.vetoed_moves;
    return RelaxOutcome::Vetoed;
  }
  ++ctx.counts.moves;
  ctx.max_relaxation = std::max(ctx.max_relaxation, plan.distance);
  return RelaxOutcome::Moved;
}

// One move of v in `param`: planned and made at once.
std::optional<RelaxOutcome> move_in(RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                                    const MoveFinder& find, bool fresh, bool may_retry) {
  PlannedMove plan = plan_in(ctx, v, param, find, fresh, may_retry);
  return make(ctx, plan);
}

// The frame of every move, planned: v's cached local map (grown once if the moved 1-ring leaves
// it), then plan_in. Counts the cache's work into `stats`; writes nothing but v's cache entry.
PlannedMove plan_with(const RemeshContext& ctx, VertexHandle v, const MoveFinder& find,
                      ParamCacheStats& stats) {
  // With one map of the whole region (thesis 4.1: "as no local parameterizations have to be
  // updated, this will significantly speedup the algorithm"), the move is planned in it first,
  // before finding out what v's map must hold (the ring's C(Delta), sorted: MapRequest) and
  // testing that the map holds it. The plan is taken when the ring maps into the region's map,
  // the move is found and the moved ring's C(Delta) lies wholly in the map: the map then covers
  // the ring as a local map must. Otherwise (the region's rim, a veto) the move is planned as
  // always: a veto in the region's map may yet be a move in a local map.
  if (const LocalParam* region_map = ctx.cache.fixed(); ctx.region_map_first && region_map) {
    PlannedMove plan = plan_in(ctx, v, *region_map, find, /*fresh=*/false, /*may_retry=*/true);
    if (plan.kind == PlannedMove::Kind::Move || plan.kind == PlannedMove::Kind::Unmoved) {
      ++stats.hits;
      ++stats.fixed_hits;
      return plan;
    }
  }
  const MapRequest request(ctx, v);
  PlannedMove skipped;
  skipped.vertex = v;
  skipped.kind = PlannedMove::Kind::Skipped;
  for (int attempt = 0; attempt < 2; ++attempt) {
    const auto misses_before = stats.misses;
    const LocalParam* param = request.get(ctx, v, /*rebuild=*/attempt > 0, stats);
    if (!param) return skipped;
    const bool fresh = stats.misses != misses_before;
    PlannedMove plan = plan_in(ctx, v, *param, find, fresh, attempt == 0);
    if (plan.kind != PlannedMove::Kind::Retry) return plan;
  }
  return skipped;
}

// The frame of every move: planned (plan_with) and made at once.
RelaxOutcome move_with(RemeshContext& ctx, VertexHandle v, const MoveFinder& find) {
  ParamCacheStats stats;
  PlannedMove plan = plan_with(ctx, v, find, stats);
  ctx.cache.add_stats(stats);
  return *make(ctx, plan);
}

MoveFinder relaxation_finder(const RemeshContext& ctx, VertexHandle v, SkeletonRole role) {
  return [&ctx, v, role](const LocalParam& param, const RingInParam& ring) {
    return role == SkeletonRole::Bone ? find_bone_move(ctx, param, v, ring)
                                      : find_free_move(ctx, param, v, ring);
  };
}

MoveFinder chooser_finder(const RemeshContext& ctx, VertexHandle v, const MoveChooser& choose) {
  return [&ctx, v, &choose](const LocalParam& param, const RingInParam& ring) {
    std::optional<Candidate> out;
    auto lp = choose(RingView{param,
                              ring.p,
                              {ring.neighbors.data(), ring.neighbors.size()},
                              {ring.neighbor_uv.data(), ring.neighbor_uv.size()}});
    if (!lp) return out;
    if (auto q = param.map(ctx.domain, *lp)) out = accept(ctx, v, ring, *lp, *q);
    return out;
  };
}

// Corners stay; without a skeleton nothing tells a boundary vertex where D's boundary goes.
bool stays(const RemeshContext& ctx, VertexHandle v, SkeletonRole role) {
  return role == SkeletonRole::Corner || (!ctx.skeleton && ctx.mesh.is_boundary(v));
}

SkeletonRole role_of(const RemeshContext& ctx, VertexHandle v) {
  return ctx.skeleton ? ctx.skeleton->role(v) : SkeletonRole::Free;
}

bool inert(const RemeshContext& ctx, VertexHandle v) {
  return ctx.mesh.status(v).deleted() || ctx.mesh.is_isolated(v);
}
}  // namespace

RelaxOutcome relax_vertex(RemeshContext& ctx, VertexHandle v) {
  if (inert(ctx, v) || !ctx.is_active(v)) return RelaxOutcome::Unmoved;
  const SkeletonRole role = role_of(ctx, v);
  if (stays(ctx, v, role)) return RelaxOutcome::Unmoved;
  return move_with(ctx, v, relaxation_finder(ctx, v, role));
}

bool prepare_map(RemeshContext& ctx, VertexHandle v) {
  if (inert(ctx, v) || stays(ctx, v, role_of(ctx, v))) return false;
  ParamCacheStats stats;
  const bool built = MapRequest(ctx, v).get(ctx, v, /*rebuild=*/false, stats) != nullptr;
  ctx.cache.add_stats(stats);
  return built;
}

std::optional<Vec3> relaxation_target(RemeshContext& ctx, VertexHandle v) {
  ParamCacheStats stats;
  auto out = relaxation_target(std::as_const(ctx), v, stats);
  ctx.cache.add_stats(stats);
  return out;
}

std::optional<Vec3> relaxation_target(const RemeshContext& ctx, VertexHandle v,
                                      ParamCacheStats& stats) {
  if (inert(ctx, v) || !ctx.is_active(v)) return std::nullopt;
  const SkeletonRole role = role_of(ctx, v);
  if (stays(ctx, v, role)) return std::nullopt;
  const MapRequest request(ctx, v);
  const MoveFinder find = relaxation_finder(ctx, v, role);
  // As plan_with: the cached map, rebuilt once when the ring does not map into it.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const auto misses_before = stats.misses;
    const LocalParam* param = request.get(ctx, v, /*rebuild=*/attempt > 0, stats);
    if (!param) return std::nullopt;
    RingInParam ring;
    if (!map_ring(ctx, *param, v, ring)) {
      if (stats.misses != misses_before) return std::nullopt;  // fresh: no better
      continue;
    }
    if (auto move = find(*param, ring)) return move->position;
    return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Vec3> checked_relaxation_target(const RemeshContext& ctx, VertexHandle v,
                                              ParamCacheStats& stats) {
  const PlannedMove plan = plan_relax(ctx, v, stats);
  switch (plan.kind) {
    case PlannedMove::Kind::Move:
      return plan.position;
    case PlannedMove::Kind::Unmoved:
    case PlannedMove::Kind::Vetoed:
      return ctx.mesh.point(v);
    case PlannedMove::Kind::Skipped:
    case PlannedMove::Kind::Retry:
      break;
  }
  return std::nullopt;
}

RelaxOutcome relax_vertex_in(RemeshContext& ctx, VertexHandle v, const LocalParam& param) {
  if (inert(ctx, v)) return RelaxOutcome::Unmoved;
  const SkeletonRole role = role_of(ctx, v);
  if (stays(ctx, v, role)) return RelaxOutcome::Unmoved;
  return *move_in(ctx, v, param, relaxation_finder(ctx, v, role), true, false);
}

RelaxOutcome move_vertex(RemeshContext& ctx, VertexHandle v, const MoveChooser& choose) {
  if (inert(ctx, v)) return RelaxOutcome::Unmoved;
  return move_with(ctx, v, chooser_finder(ctx, v, choose));
}

RelaxOutcome move_vertex_in(RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                            const MoveChooser& choose) {
  if (inert(ctx, v)) return RelaxOutcome::Unmoved;
  return *move_in(ctx, v, param, chooser_finder(ctx, v, choose), true, false);
}

PlannedMove plan_relax_in(const RemeshContext& ctx, VertexHandle v, const LocalParam& param) {
  PlannedMove plan;
  plan.vertex = v;
  if (inert(ctx, v)) return plan;
  const SkeletonRole role = role_of(ctx, v);
  if (stays(ctx, v, role)) return plan;
  return plan_in(ctx, v, param, relaxation_finder(ctx, v, role), true, false);
}

PlannedMove plan_move_in(const RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                         const MoveChooser& choose) {
  PlannedMove plan;
  plan.vertex = v;
  if (inert(ctx, v)) return plan;
  return plan_in(ctx, v, param, chooser_finder(ctx, v, choose), true, false);
}

PlannedMove plan_relax(const RemeshContext& ctx, VertexHandle v, ParamCacheStats& stats) {
  PlannedMove plan;
  plan.vertex = v;
  if (inert(ctx, v) || !ctx.is_active(v)) return plan;
  const SkeletonRole role = role_of(ctx, v);
  if (stays(ctx, v, role)) return plan;
  return plan_with(ctx, v, relaxation_finder(ctx, v, role), stats);
}

RelaxOutcome make_planned_move(RemeshContext& ctx, PlannedMove& plan) { return *make(ctx, plan); }

}  // namespace dynremesh
