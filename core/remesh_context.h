#pragma once
// The pieces of engine state the relaxation and DCM modules work on, by reference. The Remesher
// owns them; the free functions in relaxation.h and dcm.h only borrow them.
#include <array>
#include <deque>
#include <vector>

#include "core/change_set.h"
#include "core/coverage.h"
#include "core/domain.h"
#include "core/dynamic.h"
#include "core/param_cache.h"
#include "core/remesh_params.h"
#include "core/valence_store.h"

namespace dynremesh {

class Skeleton;
class DomainNearest;

struct RemeshContext {
  const Domain& domain;
  Mesh& mesh;
  LinkProperty link;
  Dynamic& dynamic;
  CoverageStore& coverage;
  LocalParamCache& cache;
  ValenceStore& valence;
  const RemeshParams& params;
  StepCounts counts;
  double max_relaxation = 0;
  // Per-corner fold test (default) or against the corners' mean normal (the sliver mending, where
  // noisy domain normals under a sliver would otherwise block every repair).
  bool strict_fold_test = true;
  // M's skeleton (corners fixed, bone vertices on D's bones); null: none, boundaries stay fixed.
  const Skeleton* skeleton = nullptr;
  // The focus of an incremental update after D moved (Remesher::move_domain): per M vertex id,
  // 1 where relaxation and DCM work; vertices created during the step (ids beyond the vector)
  // are active, they come from active edges. Null: every vertex.
  const std::vector<char>* active = nullptr;
  // Region remeshing in one map of the region (thesis 4.1, Remesher::use_region_map): a move is
  // planned in that map first, without working out which map would serve (relaxation.cpp).
  bool region_map_first = false;
  // An incremental step: one the active set restricted or probes, or a focused one (modeling).
  // Not a full step of the thesis' iteration (dcm.cpp: no collapse then undoes a recent split).
  bool incremental = false;
  // The nearest point of D (fold_split.h), for the test of triangles that cannot follow D; the
  // Remesher's (Remesher::context always sets it).
  DomainNearest* nearest = nullptr;
  // The step's record of changes (the Remesher's): lets the sliver passes after the first look
  // only where the one before changed M. Null: every pass looks at every face.
  const ChangeRecorder* changes = nullptr;
  // Whether moves, flips and collapses are refused when they make a triangle that cannot follow
  // D (fold_split.h, with RemeshParams::follow_thin_parts).
  bool keep_following = true;
  bool follows_thin_parts() const { return keep_following && params.follow_thin_parts; }
  // Per M vertex id from split_origins_base on, for a vertex a split made: the step
  // (RemeshContext::iteration) and the two ends of the edge it split; the Remesher's, kept across
  // steps. In an incremental step no collapse merges a vertex split off in this step or the one
  // before with an end of its edge (dcm.cpp). Only vertices made after M0 can be split off, so
  // the ids below the base (M0's vertex count) have no entries: a region's first split on igea
  // otherwise set up 8.6 MB of entries for M0's 134k vertices, 0.05 s of one step.
  struct SplitOrigin {
    int step = -2;  // none
    int a = -1, b = -1;
    Vec3 pa, pb;  // where a and b were then
  };
  std::vector<SplitOrigin>* split_origins = nullptr;
  std::size_t split_origins_base = 0;
  int iteration = 0;  // the step under way (1 for the first)
  void mark_split(VertexHandle created, VertexHandle a, VertexHandle b) {
    if (!split_origins) return;
    const auto id = static_cast<std::size_t>(created.idx());
    if (id < split_origins_base) return;  // not made by an operation (cannot happen)
    const std::size_t i = id - split_origins_base;
    if (i >= split_origins->size()) split_origins->resize(mesh.n_vertices() - split_origins_base);
    (*split_origins)[i] = {iteration, a.idx(), b.idx(), mesh.point(a), mesh.point(b)};
  }
  // Whether merging u and v would undo a split of this step or the one before (either way
  // round).
  bool undoes_recent_split(VertexHandle u, VertexHandle v) const {
    const SplitOrigin* o = split_between(u, v);
    return o && o->step >= iteration - 1;
  }
  // The splits collapses undid in incremental steps, by where the split edge's ends were: a split
  // from (nearly) there again is refused (wants_split in dcm.cpp). A session on bunny otherwise
  // went split, flips, collapse, ... on one edge every three steps for ever (the edge rests 2 %
  // over eps_max; its split's new vertex relaxes to within eps_min of an end): the same places
  // each time, as the steps are deterministic. The Remesher's, the latest kUndoneSplits kept.
  std::deque<std::array<Vec3, 2>>* undone_splits = nullptr;
  static constexpr std::size_t kUndoneSplits = 1024;
  // After a collapse of `from` into `to`: remembers the split it undid, if any.
  void note_collapse(VertexHandle from, VertexHandle to) {
    if (!incremental || !undone_splits) return;
    const SplitOrigin* o = split_between(from, to);
    if (!o) return;
    if (undone_splits->size() >= kUndoneSplits) undone_splits->pop_front();
    undone_splits->push_back({o->pa, o->pb});
  }
  // Whether splitting edge a-b, where a and b are now, repeats an undone split: both ends within
  // kUndoneSplitTolerance x the target edge of where that split's were (the cycle's steps relax
  // its vertices in another order, vertex ids being new, so the places agree to rounding only).
  static constexpr double kUndoneSplitTolerance = 0.01;
  bool repeats_undone_split(VertexHandle a, VertexHandle b) const {
    if (!incremental || !undone_splits) return false;
    const Vec3 &pa = mesh.point(a), &pb = mesh.point(b);
    const double tol = kUndoneSplitTolerance * params.targets.target(), tol2 = tol * tol;
    auto near = [tol2](const Vec3& p, const Vec3& q) { return (p - q).sqrnorm() <= tol2; };
    for (const auto& u : *undone_splits)
      if ((near(u[0], pa) && near(u[1], pb)) || (near(u[0], pb) && near(u[1], pa))) return true;
    return false;
  }

  // The split that made u from an edge with end v, or v from one with end u; null: none.
  const SplitOrigin* split_between(VertexHandle u, VertexHandle v) const {
    auto made_on = [this](VertexHandle created, VertexHandle end) -> const SplitOrigin* {
      const auto id = static_cast<std::size_t>(created.idx());
      if (!split_origins || id < split_origins_base) return nullptr;
      const std::size_t i = id - split_origins_base;
      if (i >= split_origins->size()) return nullptr;
      const SplitOrigin& o = (*split_origins)[i];
      return o.step > -2 && (o.a == end.idx() || o.b == end.idx()) ? &o : nullptr;
    };
    const SplitOrigin* o = made_on(u, v);
    return o ? o : made_on(v, u);
  }

  bool is_active(VertexHandle v) const {
    return !active || static_cast<std::size_t>(v.idx()) >= active->size() || (*active)[v.idx()];
  }
  // An edge is worked on when both endpoints are active, so no operation reaches past the
  // focus' one-ring.
  bool is_active(EdgeHandle e) const {
    if (!active) return true;
    const auto h = mesh.halfedge_handle(e, 0);
    return is_active(mesh.from_vertex_handle(h)) && is_active(mesh.to_vertex_handle(h));
  }
  // A face likewise: all three corners active.
  bool is_active(FaceHandle f) const {
    if (!active) return true;
    for (auto v : mesh.fv_range(f))
      if (!is_active(v)) return false;
    return true;
  }

  const LinkPoint& link_of(VertexHandle v) const { return mesh.property(link, v); }
  // The unit normal of D under a link point (the face normal of its D triangle).
  const Vec3& domain_normal(VertexHandle v) const { return domain.normal(link_of(v).face); }
};

// True when normal n agrees with D at link point lp: with the normal of its face, or for a point
// on an edge or vertex of D with the normal of any face containing it (a vertex on a crease
// belongs to both sides; testing one arbitrary face there froze every vertex on a crease).
bool agrees_with_domain(const Domain& d, const LinkPoint& lp, const Vec3& n);
// True when the 3D triangle (a, b, c) of M faces the same way as D under its corners (at link
// points la, lb, lc): the normal check that vetoes fold-overs (our addition to the thesis; the
// peers' fold-overs come from the lack of it). A degenerate triangle does not pass.
bool faces_like_domain(const Domain& d, const Vec3& a, const Vec3& b, const Vec3& c,
                       const LinkPoint& la, const LinkPoint& lb, const LinkPoint& lc);
bool faces_like_domain(const RemeshContext& ctx, const Vec3& a, const Vec3& b, const Vec3& c,
                       VertexHandle va, VertexHandle vb, VertexHandle vc);

}  // namespace dynremesh
