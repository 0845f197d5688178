#pragma once
// Dynamic Connectivity Meshes (thesis 3.2): edge splits above eps_max, half-edge collapses below
// eps_min, and flips that lower the valence excess. Each operator goes through Dynamic; the
// vertices an operation touched are relaxed and their edges flip-tested right away (3.2).
//
// The strategies (which edge, which direction, whether a flip helps) live here and not in Hub
// clients: thesis A.1 separates influencing the optimisation from keeping data up to date, and a
// Hub veto would also block forced flips such as the one inside a 1-to-4 split.
#include "core/remesh_context.h"

namespace dynremesh {

// Splits every edge longer than eps_max (new edges included) with the new vertex on its parent.
void split_long_edges(RemeshContext& ctx);
// One such split of e: the new vertex on its parent (e's first endpoint), relaxed at once and its
// edges flip-tested; undone when the vertex cannot leave its parent. Returns whether it stayed.
// Other strategies that refine (fold_split.h) split through it.
bool split_at_parent(RemeshContext& ctx, EdgeHandle e);
// DCM's band scale on e: the mean of the sizing field's L / T at its ends (exactly 1 without a
// field).
double edge_scale(const RemeshContext& ctx, EdgeHandle e);
// Collapses every edge shorter than eps_min when the result stays 2-manifold, keeps D's boundary,
// folds nothing over, and makes no edge longer than eps_max.
void collapse_short_edges(RemeshContext& ctx);
// Passes of valence-balancing flips over all edges (until none flips, at most four).
void flip_edges(RemeshContext& ctx);

// Beyond the thesis: triangles whose smallest angle is below the threshold are mended after the
// relaxation sweep, a flat one by flipping its longest edge (when that raises the minimum angle),
// a needle by collapsing its shortest edge (when the collapse is allowed).
void remove_slivers(RemeshContext& ctx, double min_angle_degrees);

// The single-edge tests, exposed for the tests and for other strategies (features, regions).
bool flip_improves_angles(const RemeshContext& ctx, EdgeHandle e);
bool flip_keeps_geometry(const RemeshContext& ctx, EdgeHandle e);
// max_edge_factor scales the eps_max limit on the edges the collapse creates.
bool collapse_allowed(RemeshContext& ctx, HalfedgeHandle h, double max_edge_factor = 1.0);
bool try_flip(RemeshContext& ctx, EdgeHandle e);

}  // namespace dynremesh
