#include "core/dcm.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/active_elements.h"
#include "core/angle_smoothing.h"
#include "core/crease_chord.h"
#include "core/fold_split.h"
#include "core/geometry.h"
#include "core/relaxation.h"
#include "core/sizing_field.h"
#include "core/skeleton.h"

namespace dynremesh {

namespace {

double edge_length(const Mesh& m, EdgeHandle e) { return m.calc_edge_length(e); }

int sqr(int x) { return x * x; }

// The local scale of DCM's band on the edge a-b: the mean of the sizing field's L / T at its
// endpoints (exactly 1 without a field).
double edge_scale(const RemeshContext& ctx, VertexHandle a, VertexHandle b) {
  if (!ctx.params.sizing) return 1.0;
  return 0.5 * (band_scale(ctx.params, ctx.domain, ctx.link_of(a)) +
                band_scale(ctx.params, ctx.domain, ctx.link_of(b)));
}

// Relax the vertex an operation touched (unless done already) and flip-test the edges around
// it (thesis 3.2).
void settle(RemeshContext& ctx, VertexHandle v, bool relax = true) {
  if (ctx.mesh.status(v).deleted()) return;
  if (relax) relax_vertex(ctx, v);
  std::vector<EdgeHandle> around;
  for (auto e : ctx.mesh.ve_range(v)) around.push_back(e);
  for (auto e : around)
    if (!ctx.mesh.status(e).deleted()) try_flip(ctx, e);
}

// The two triangles (a, b, c) and (b, a, d) at the interior edge a-b.
struct EdgeQuad {
  VertexHandle a, b, c, d;
};

EdgeQuad edge_quad(const Mesh& m, EdgeHandle e) {
  const auto h = m.halfedge_handle(e, 0);
  return {m.from_vertex_handle(h), m.to_vertex_handle(h),
          m.to_vertex_handle(m.next_halfedge_handle(h)),
          m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(h)))};
}

int valence_excess_change(const RemeshContext& ctx, EdgeHandle e) {
  // Flipping a-b to c-d: a and b lose a neighbour, c and d gain one.
  const EdgeQuad q = edge_quad(ctx.mesh, e);
  auto excess = [&](VertexHandle v, int delta) {
    return sqr(ctx.valence.valence(v) + delta - ctx.valence.target(v));
  };
  return excess(q.a, -1) + excess(q.b, -1) + excess(q.c, 1) + excess(q.d, 1) -
         (excess(q.a, 0) + excess(q.b, 0) + excess(q.c, 0) + excess(q.d, 0));
}
}  // namespace

namespace {
// The chord tolerance on creases (crease_chord.h): bone edges that cut their
// crease by more are split down to this fraction of eps_min.
constexpr double kBoneSplitFloor = 0.5;

// Whether the M bone edge a-b would cut its crease by more than the tolerance.
bool cuts_crease(const RemeshContext& ctx, VertexHandle a, VertexHandle b) {
  const auto excess = crease_chord_excess(ctx, ctx.link_of(a), ctx.link_of(b));
  return excess && *excess > 0;
}

// Whether DCM splits e: longer than the band (thesis 3.2), or a bone edge that cuts its crease
// (see kBoneChordTolerance) whose halves stay above the floor.
bool wants_split(const RemeshContext& ctx, EdgeHandle e) {
  const double length = edge_length(ctx.mesh, e), scale = edge_scale(ctx, e);
  const auto h0 = ctx.mesh.halfedge_handle(e, 0);
  if (length > ctx.params.targets.eps_max * scale)
    return !ctx.repeats_undone_split(ctx.mesh.from_vertex_handle(h0),
                                     ctx.mesh.to_vertex_handle(h0));
  if (!ctx.skeleton || !ctx.skeleton->is_bone(e) || ctx.mesh.is_boundary(e) ||
      !(length > 2 * kBoneSplitFloor * ctx.params.targets.eps_min * scale))
    return false;
  const VertexHandle a = ctx.mesh.from_vertex_handle(h0), b = ctx.mesh.to_vertex_handle(h0);
  return cuts_crease(ctx, a, b) && !ctx.repeats_undone_split(a, b);
}
}  // namespace

bool flip_improves_angles(const RemeshContext& ctx, EdgeHandle e) {
  const EdgeQuad q = edge_quad(ctx.mesh, e);
  const Vec3 &pa = ctx.mesh.point(q.a), &pb = ctx.mesh.point(q.b), &pc = ctx.mesh.point(q.c),
             &pd = ctx.mesh.point(q.d);
  const double before = std::min(min_angle(pa, pb, pc), min_angle(pb, pa, pd));
  const double after = std::min(min_angle(pc, pa, pd), min_angle(pc, pd, pb));
  return after > before + 1e-9;
}

bool flip_keeps_geometry(const RemeshContext& ctx, EdgeHandle e) {
  const EdgeQuad q = edge_quad(ctx.mesh, e);
  const Vec3 &pa = ctx.mesh.point(q.a), &pb = ctx.mesh.point(q.b), &pc = ctx.mesh.point(q.c),
             &pd = ctx.mesh.point(q.d);
  // (a, b, c) and (b, a, d) become (c, a, d) and (c, d, b).
  if (!faces_like_domain(ctx, pc, pa, pd, q.c, q.a, q.d)) return false;
  if (!faces_like_domain(ctx, pc, pd, pb, q.c, q.d, q.b)) return false;
  const Vec3 n1 = triangle_normal_unnormalized(pc, pa, pd);
  const Vec3 n2 = triangle_normal_unnormalized(pc, pd, pb);
  if (!(OpenMesh::dot(n1, n2) > 0)) return false;
  // Nor may the pair become triangles that cannot follow D (fold_split.h).
  return flip_keeps_following(ctx, e);
}

bool try_flip(RemeshContext& ctx, EdgeHandle e) {
  if (!ctx.is_active(e) || ctx.mesh.is_boundary(e)) return false;
  // The thesis' criterion is the valence excess; beyond it, a flip that leaves the excess
  // unchanged but raises the smaller minimum angle of the pair is taken too (a Delaunay-like
  // tie-break that removes slivers the valence test cannot see). The cheap valence test runs
  // first: most edges fail it, and OpenMesh's is_flip_ok walks a 1-ring.
  const int change = valence_excess_change(ctx, e);
  if (change > 0) return false;
  if (!ctx.mesh.is_flip_ok(e)) return false;
  if (change == 0 && !flip_improves_angles(ctx, e)) return false;
  if (!flip_keeps_geometry(ctx, e)) return false;
  if (!ctx.dynamic.flip(e)) return false;
  ++ctx.counts.flips;
  return true;
}

double edge_scale(const RemeshContext& ctx, EdgeHandle e) {
  const auto h = ctx.mesh.halfedge_handle(e, 0);
  return edge_scale(ctx, ctx.mesh.from_vertex_handle(h), ctx.mesh.to_vertex_handle(h));
}

bool split_at_parent(RemeshContext& ctx, EdgeHandle e) {
  const auto h = ctx.mesh.halfedge_handle(e, 0);
  const VertexHandle parent = ctx.mesh.from_vertex_handle(h), other = ctx.mesh.to_vertex_handle(h);
  if (!ctx.dynamic.split(e, parent)) return false;
  const VertexHandle created = ctx.dynamic.data().new_vertex;
  if (relax_vertex(ctx, created) != RelaxOutcome::Moved) {
    // The new vertex could not leave its parent (no valid local map this time): undo the split
    // rather than leave degenerate triangles for the next operations to trip over.
    const auto back = ctx.mesh.find_halfedge(created, parent);
    if (back.is_valid() && ctx.dynamic.collapse(back)) return false;
  }
  ++ctx.counts.splits;
  ctx.mark_split(created, parent, other);
  settle(ctx, created, /*relax=*/false);
  return true;
}

void split_long_edges(RemeshContext& ctx) {
  // Only the edges that exist now: a new half whose vertex could not be relaxed yet would
  // otherwise be split again and again within one pass. Long halves wait for the next iteration.
  for (int i : pass_edges(ctx, ctx.mesh.n_edges())) {
    const EdgeHandle e(i);
    if (ctx.mesh.status(e).deleted() || !ctx.is_active(e) || !wants_split(ctx, e)) continue;
    split_at_parent(ctx, e);
  }
  ctx.dynamic.end(Op::Split);
}

bool collapse_allowed(RemeshContext& ctx, HalfedgeHandle h, double max_edge_factor) {
  Mesh& m = ctx.mesh;  // is_collapse_ok is not const in OpenMesh
  const VertexHandle from = m.from_vertex_handle(h), to = m.to_vertex_handle(h);
  // D's boundary is kept: a boundary vertex may only slide into a boundary neighbour along the
  // boundary.
  if (m.is_boundary(from) && !m.is_boundary(m.edge_handle(h))) return false;
  // In an incremental step (restricted, probing or focused), no split of this step or the one
  // before undone: its new vertex, relaxed into place, may have come closer than eps_min to an
  // end (the halves of a split edge are only longer than eps_min at the midpoint), and the undo
  // seeds the same vertices again, so the next step meets the same ring. In sessions on bunny that
  // made split, collapse, split, ... on the same edges for ever: within one step, and, with the
  // sweep in parts, over two (the new vertex merged with an end of its edge in the next step, the
  // step after splitting again), and in the probes' passes (a split at an edge 2 % over eps_max
  // whose new vertex relaxed sideways, the old end merged into it, every probe). Full steps keep
  // the undo: in the benchmark's five full iterations refusing it cost folds, angles and Hausdorff
  // distance (docs/engine.md).
  if (ctx.incremental && ctx.undoes_recent_split(from, to)) return false;
  // The skeleton's rules (its Hub veto enforces them; asking first lets the caller try the other
  // direction instead).
  if (ctx.skeleton && !ctx.skeleton->collapse_ok(h)) return false;
  // A collapse along a bone makes the bone edge to-n (n from's other bone neighbour): not if that
  // cuts the crease (the chord tolerance above; otherwise its split halves collapse back).
  if (ctx.skeleton && ctx.skeleton->is_bone(m.edge_handle(h)) && !m.is_boundary(m.edge_handle(h))) {
    const auto [a, b] = ctx.skeleton->bone_neighbors(from);
    const VertexHandle n = a == to ? b : a;
    if (n.is_valid() && n != to && cuts_crease(ctx, to, n)) return false;
  }
  const Vec3& pt = m.point(to);
  const double eps_max = ctx.params.targets.eps_max * max_edge_factor;
  // No edge may become longer than eps_max, unless it was already that long (a vertex that sits
  // on its parent after a split collapses back without changing any length).
  const Vec3& pf = m.point(from);
  for (auto n : m.vv_range(from)) {
    if (n == to) continue;
    const double now = (m.point(n) - pt).norm();
    const double limit = eps_max * edge_scale(ctx, n, to);  // the local band (sizing field)
    if (now > limit && now > (m.point(n) - pf).norm()) return false;
  }
  // The link condition last among the cheap tests: OpenMesh's check is several times the cost of
  // the length test above, which rejects most candidates.
  if (!m.is_collapse_ok(h)) return false;
  // Every face that survives around `from` must keep facing like D with `to` in its place.
  for (auto hh : m.voh_range(from)) {
    if (m.is_boundary(hh)) continue;
    const VertexHandle a = m.to_vertex_handle(hh);
    const VertexHandle b = m.to_vertex_handle(m.next_halfedge_handle(hh));
    if (a == to || b == to) continue;
    if (!faces_like_domain(ctx, pt, m.point(a), m.point(b), to, a, b)) return false;
  }
  // Nor may it bring back a triangle that cannot follow D (fold_split.h): the split pass refines
  // thin rims below eps_min, and this pass would otherwise undo it in the next iteration.
  return collapse_keeps_following(ctx, h);
}

namespace {
// A collapse of the passes (collapse_allowed said yes), counted; the split it undid, if any, is
// remembered (RemeshContext::note_collapse).
bool collapse_counted(RemeshContext& ctx, HalfedgeHandle h) {
  const VertexHandle removed = ctx.mesh.from_vertex_handle(h), kept = ctx.mesh.to_vertex_handle(h);
  if (!ctx.dynamic.collapse(h)) return false;
  ctx.note_collapse(removed, kept);
  ++ctx.counts.collapses;
  return true;
}
}  // namespace

void collapse_short_edges(RemeshContext& ctx) {
  const double eps_min = ctx.params.targets.eps_min;
  for (int i : pass_edges(ctx, ctx.mesh.n_edges())) {
    const EdgeHandle e(i);
    if (ctx.mesh.status(e).deleted() || !ctx.is_active(e) ||
        edge_length(ctx.mesh, e) >= eps_min * edge_scale(ctx, e))
      continue;
    // Remove the endpoint whose removal helps the valences most: the lower-valence one keeps the
    // fan balanced (its neighbours move to the other endpoint).
    HalfedgeHandle h0 = ctx.mesh.halfedge_handle(e, 0), h1 = ctx.mesh.halfedge_handle(e, 1);
    if (ctx.valence.valence(ctx.mesh.from_vertex_handle(h1)) <
        ctx.valence.valence(ctx.mesh.from_vertex_handle(h0)))
      std::swap(h0, h1);
    HalfedgeHandle chosen;
    if (collapse_allowed(ctx, h0)) {
      chosen = h0;
    } else if (collapse_allowed(ctx, h1)) {
      chosen = h1;
    } else {
      continue;
    }
    const VertexHandle kept = ctx.mesh.to_vertex_handle(chosen);
    if (!collapse_counted(ctx, chosen)) continue;
    settle(ctx, kept, ctx.params.relax_after_collapse);
  }
  ctx.dynamic.end(Op::Collapse);
}

void flip_edges(RemeshContext& ctx) {
  // Repeat the pass while it still flips (bounded): one flip can enable its neighbour's.
  for (int pass = 0; pass < 4; ++pass) {
    const std::size_t before = ctx.counts.flips;
    // Flips make no edges, so the pass's edges are those there are now (active_elements.h).
    for (int i : pass_edges(ctx, ctx.mesh.n_edges())) {
      const EdgeHandle e(i);
      if (!ctx.mesh.status(e).deleted()) try_flip(ctx, e);
    }
    if (ctx.counts.flips == before) break;
  }
  ctx.dynamic.end(Op::Flip);
}

namespace {
// The halfedge of f opposite its largest angle (the longest edge) and the one of its shortest
// edge.
std::pair<HalfedgeHandle, HalfedgeHandle> longest_and_shortest(const Mesh& m, FaceHandle f) {
  HalfedgeHandle longest, shortest;
  double lmax = -1, lmin = std::numeric_limits<double>::max();
  for (auto h : m.fh_range(f)) {
    const double len = m.calc_edge_length(h);
    if (len > lmax) lmax = len, longest = h;
    if (len < lmin) lmin = len, shortest = h;
  }
  return {longest, shortest};
}

// face_min_angle(m, f) >= threshold, with cos_threshold = cos(threshold), deciding from the
// cosines where they are clear of the threshold by far more than acos' error: the sliver pass
// tests every face, nearly all far from the threshold, and acos is the costly part of the test.
// The same answer as the comparison of the angles, bit for bit.
bool face_min_angle_at_least(const Mesh& m, FaceHandle f, double threshold, double cos_threshold) {
  const std::array<Vec3, 3> p = face_corners(m, f);
  constexpr double kClear = 1e-9;
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = p[(i + 1) % 3] - p[i], w = p[(i + 2) % 3] - p[i];
    const double d = u.norm() * w.norm();
    if (!(d > 0)) return !(threshold > 0);
    const double c = std::clamp(OpenMesh::dot(u, w) / d, -1.0, 1.0);
    if (c < cos_threshold - kClear) continue;      // the angle is clearly above the threshold
    if (c > cos_threshold + kClear) return false;  // clearly below
    if (std::acos(c) < threshold) return false;
  }
  return true;
}

// "FBC" for a face's vertices in order: free, bone, corner (for the trace of kept slivers).
std::string roles(const RemeshContext& ctx, FaceHandle f) {
  std::string out;
  for (auto v : ctx.mesh.fv_range(f)) {
    const auto r = ctx.skeleton ? ctx.skeleton->role(v) : SkeletonRole::Free;
    out += r == SkeletonRole::Free ? 'F' : r == SkeletonRole::Bone ? 'B' : 'C';
  }
  return out;
}
}  // namespace

constexpr double kSliverEdgeFactor = 1.5;
// Passes of the mending while one still mends something. The faces a pass's collapses make are
// seen by the next pass only, so the last pass can leave new slivers: 3 passes left tweety.off
// with one 29.8-degree triangle; 6 mend it (measured: the min angle target on 9 of the 10 shared
// meshes with the angle move below, 7 before).
constexpr int kSliverPasses = 6;

namespace {
// Which faces a sliver pass after the first must look at to do what a pass over every face
// does: those the pass before left stuck (tried again), and those made, re-cornered or with a
// corner moved since that pass began, up to the moment asked (a mend can make a new sliver of a
// face later in the pass, which a pass over every face then meets). Any other face passed the
// angle test with the corners it has now, so a whole pass would only test it again.
class SliverRevisit {
 public:
  SliverRevisit(const RemeshContext& ctx, ChangeRecorder::Mark since, const std::vector<int>& stuck)
      : ctx_(ctx), cursor_(since), marked_(ctx.mesh.n_faces(), 0) {
    for (int f : stuck) marked_[f] = 1;
  }
  bool wanted(int f) {
    absorb();
    return marked_[f];
  }

 private:
  void absorb() {
    for (int f : ctx_.changes->faces_changed_since(cursor_)) mark(f);
    for (int v : ctx_.changes->moved_since(cursor_)) {
      const VertexHandle vh(v);
      if (ctx_.mesh.status(vh).deleted()) continue;
      for (auto f : ctx_.mesh.vf_range(vh)) mark(f.idx());
    }
    cursor_ = ctx_.changes->mark();
  }
  void mark(int f) {
    if (static_cast<std::size_t>(f) < marked_.size()) marked_[f] = 1;
  }
  const RemeshContext& ctx_;
  ChangeRecorder::Mark cursor_;
  std::vector<char> marked_;  // per face id at the pass's start
};

// One pass over the faces that exist now (those `revisit` wants, when given); returns how many
// slivers it mended, and in `stuck` the ids of those it could not.
std::size_t mend_slivers(RemeshContext& ctx, double threshold, SliverRevisit* revisit,
                         std::vector<int>& stuck) {
  std::size_t mended_total = 0;
  stuck.clear();
  const double cos_threshold = std::cos(threshold);
  for (int i : pass_faces(ctx, ctx.mesh.n_faces())) {
    const FaceHandle f(i);
    if (ctx.mesh.status(f).deleted() || !ctx.is_active(f) || (revisit && !revisit->wanted(i)) ||
        face_min_angle_at_least(ctx.mesh, f, threshold, cos_threshold))
      continue;
    const auto [longest, shortest] = longest_and_shortest(ctx.mesh, f);
    bool mended = false;
    ctx.strict_fold_test = false;
    // A flat sliver (one angle near 180 degrees): flip its longest edge when that helps.
    const EdgeHandle e = ctx.mesh.edge_handle(longest);
    if (!ctx.mesh.is_boundary(e) && ctx.mesh.is_flip_ok(e) && flip_improves_angles(ctx, e) &&
        flip_keeps_geometry(ctx, e) && ctx.dynamic.flip(e)) {
      ++ctx.counts.flips;
      for (auto v : {ctx.dynamic.data().quad[2], ctx.dynamic.data().quad[3]}) relax_vertex(ctx, v);
      ++mended_total;
      continue;
    }
    ctx.strict_fold_test = true;  // collapses move a vertex: keep the full fold test
    // A needle (one short edge): collapse it. A sliver is worse than an edge somewhat longer
    // than eps_max (the next split pass shortens that), so the length limit is looser here.
    for (auto h : {shortest, ctx.mesh.opposite_halfedge_handle(shortest)}) {
      if (!collapse_allowed(ctx, h, kSliverEdgeFactor)) continue;
      const VertexHandle kept = ctx.mesh.to_vertex_handle(h);
      if (!collapse_counted(ctx, h)) continue;
      settle(ctx, kept);
      mended = true;
      break;
    }
    // Neither a flip nor a collapse: move a free corner to where its ring's angles are best.
    if (!mended) {
      std::array<VertexHandle, 3> corners;
      std::size_t k = 0;
      for (auto v : ctx.mesh.fv_range(f)) corners[k++] = v;
      for (auto v : corners)
        if (improve_ring_angles(ctx, v, threshold)) {
          mended = true;
          break;
        }
    }
    if (mended) ++mended_total;
    if (!mended) {
      stuck.push_back(i);
      // The reasons cost two more geometric tests: only when someone reads them.
      if (spdlog::should_log(spdlog::level::trace))
        spdlog::trace(
            "sliver {} ({:.2f} deg) kept: longest edge bone {} boundary {} flip_ok {} "
            "improves {} keeps_geometry {} roles {}",
            f.idx(), face_min_angle(ctx.mesh, f) * 180 / M_PI,
            ctx.skeleton && ctx.skeleton->is_bone(e), ctx.mesh.is_boundary(e),
            ctx.mesh.is_flip_ok(e), ctx.mesh.is_flip_ok(e) && flip_improves_angles(ctx, e),
            ctx.mesh.is_flip_ok(e) && flip_keeps_geometry(ctx, e), roles(ctx, f));
    }
  }
  ctx.strict_fold_test = true;
  return mended_total;
}
}  // namespace

void remove_slivers(RemeshContext& ctx, double min_angle_degrees) {
  const double threshold = min_angle_degrees * M_PI / 180.0;
  // Mending moves vertices, which can make new slivers next to the mended ones (and collapses
  // make faces the pass has not seen): repeat while a pass mends something, a few times at most.
  std::vector<int> stuck;
  // With a sizing field, triangles where the size grades are legitimately less regular, and
  // repeated mending there collapses the fine side (measured on bunny with the curvature field:
  // rank correlation of edge length with the field 0.88 with one pass, 0.79 with three).
  const int passes = ctx.params.sizing && !ctx.params.sizing->is_uniform() ? 1 : kSliverPasses;
  // The first pass looks at every face; the later ones only where the pass before changed M: the
  // same mends in the same order, for half the instructions (bunny, 5 iterations: 624 -> 311 M,
  // the passes after the first had tested every face again). walk_all_elements keeps every pass
  // whole, the tests' reference.
  const bool revisit = ctx.changes && !ctx.params.walk_all_elements;
  std::optional<SliverRevisit> since_last;
  for (int pass = 0; pass < passes; ++pass) {
    const ChangeRecorder::Mark mark = revisit ? ctx.changes->mark() : ChangeRecorder::Mark{};
    if (mend_slivers(ctx, threshold, since_last ? &*since_last : nullptr, stuck) == 0) break;
    if (revisit) since_last.emplace(ctx, mark, stuck);
  }
  if (!stuck.empty()) spdlog::debug("{} slivers could not be mended", stuck.size());
  ctx.dynamic.end(Op::Collapse);
}

}  // namespace dynremesh
