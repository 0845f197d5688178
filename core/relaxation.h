#pragma once
// Vertex relaxation (thesis 3.1): the weighted 2D umbrella operator, evaluated in the vertex's
// local parameterization and lifted back to D through the link.
#include <boost/container/small_vector.hpp>
#include <functional>
#include <optional>
#include <span>
#include <vector>

#include "core/remesh_context.h"

namespace dynremesh {

enum class RelaxOutcome { Moved, Unmoved, Vetoed, Skipped };

// One relaxation of v: p <- p + lambda U(p). The move is restricted to the kernel of v's 1-ring
// in the parameter plane and to the local domain; a move that would fold a triangle of M in 3D is
// halved up to params.max_step_halvings times, then v keeps its place (Vetoed). Skipped: no
// valid local parameterization this time. Boundary vertices slide along D's boundary only.
RelaxOutcome relax_vertex(RemeshContext& ctx, VertexHandle v);
// Makes sure v's cached local map serves its current 1-ring, building it if needed, without
// moving anything (what relax_vertex would fetch first). False when v does not relax (deleted,
// isolated, a corner) or no map could be built.
bool prepare_map(RemeshContext& ctx, VertexHandle v);

// Where relax_vertex would move v now, without moving it (the active set's probe,
// core/active_set.h): the position the relaxation finds in v's map, before C(Delta) of the moved
// ring is measured and before Dynamic's vetoes. nullopt: v does not relax (deleted, isolated, a
// corner, not active) or no move was found. Builds v's map when the cache has none that serves.
std::optional<Vec3> relaxation_target(RemeshContext& ctx, VertexHandle v);
// The same, counting the cache's work into `stats`: it moves nothing and writes only v's cache
// entry, so the probe may ask many vertices concurrently (each call with stats of its own).
std::optional<Vec3> relaxation_target(const RemeshContext& ctx, VertexHandle v,
                                      ParamCacheStats& stats);
// Where the relaxation would really take v: relaxation_target's move after the checks that
// follow it (C(Delta) of the moved ring measured, a triangle that could follow D made into one
// that cannot: vetoed). Its own place when the move would be vetoed; nullopt when v would be
// skipped. Costs a ring measurement more, so the probe asks it only of would-be seeds. (When the
// moved ring leaves even the map this grows, relaxing grows it once more and may go elsewhere.)
std::optional<Vec3> checked_relaxation_target(const RemeshContext& ctx, VertexHandle v,
                                              ParamCacheStats& stats);

// v's 1-ring as a move chooser sees it: v's local map, v and its neighbours in the plane.
struct RingView {
  const LocalParam& param;
  Vec2 p;
  std::span<const VertexHandle> neighbors;
  std::span<const Vec2> neighbor_uv;
};
using MoveChooser = std::function<std::optional<LinkPoint>(const RingView&)>;

// A move chosen by the caller (feature snapping): `choose` returns the link point to move to,
// or nullopt. The move is checked like a relaxation move (kernel of the 1-ring, fold test), keeps
// C(Delta) up to date and goes through Dynamic (so the skeleton's vetoes apply).
RelaxOutcome move_vertex(RemeshContext& ctx, VertexHandle v, const MoveChooser& choose);

// relax_vertex and move_vertex in a map the caller built instead of v's cached one (e.g. a disk
// around v's 1-ring without C(Delta)'s faces, where the cached map's domain would not be a disk
// on a coarse M); v and its neighbours must map into it, else Skipped.
RelaxOutcome relax_vertex_in(RemeshContext& ctx, VertexHandle v, const LocalParam& param);
RelaxOutcome move_vertex_in(RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                            const MoveChooser& choose);

// Relaxation in two halves, so that the moves of vertices whose 2-rings are disjoint can be worked
// out concurrently (they read nothing another one writes: a move changes its vertex and the
// C(Delta) of its ring faces, which only vertices within two rings read, as neighbour weights)
// and then made one after another in a fixed order, deterministically.
struct PlannedMove {
  enum class Kind { Move, Unmoved, Vetoed, Skipped, Retry };
  using RingCoverage = boost::container::small_vector<std::pair<FaceHandle, Coverage>, 12>;
  VertexHandle vertex;
  Kind kind = Kind::Unmoved;
  LinkPoint link;         // Move: where v goes
  Vec3 position;          // its lift
  double distance = 0;    // how far that is
  RingCoverage coverage;  // C(Delta) of v's ring faces after the move
  const LocalParam* param = nullptr;
};
// The first half of relax_vertex_in: reads M, D, the link and C(Delta), changes nothing. Safe to
// run concurrently for vertices at least three edges apart while nothing else changes M.
PlannedMove plan_relax_in(const RemeshContext& ctx, VertexHandle v, const LocalParam& param);
// The first half of move_vertex_in, likewise.
PlannedMove plan_move_in(const RemeshContext& ctx, VertexHandle v, const LocalParam& param,
                         const MoveChooser& choose);
// relax_vertex's first half: v's cached map (built or grown when needed, as relax_vertex does)
// and the move planned in it, the cache's work counted into `stats` (add them to the cache's
// figures afterwards). Writes nothing but v's cache entry, so it is safe to run concurrently for
// vertices at least three edges apart while nothing changes M; make_planned_move then makes the
// move, and planning then making gives exactly what relax_vertex gives.
PlannedMove plan_relax(const RemeshContext& ctx, VertexHandle v, ParamCacheStats& stats);
// The second half: the move through Dynamic (which may still veto it) and the step's counts.
RelaxOutcome make_planned_move(RemeshContext& ctx, PlannedMove& plan);

}  // namespace dynremesh
