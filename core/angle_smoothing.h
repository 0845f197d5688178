#pragma once
// An angle-improving move of one vertex (beyond the thesis): the last resort of the sliver
// mending (dcm.h) for a thin triangle that neither a flip nor a collapse can repair. The umbrella
// relaxation moves a vertex to its neighbours' area-weighted centre, which balances sizes, not
// angles; a triangle of 27-30 degrees can sit in a ring that no flip improves and whose shortest
// edge may not collapse (joint.off and tweety.off kept one each after 5 iterations). The move
// tries points on the way from the vertex to the plain centroid of its neighbours in its local
// map and takes the one whose 1-ring has the largest smallest angle in 3D, only if that leaves
// no angle of the ring below the mending threshold (a move that only improves would let the
// mending passes trade slivers back and forth).
#include "core/remesh_context.h"

namespace dynremesh {

// Moves free interior vertex v (through Dynamic, checked like a relaxation move) to a point where
// every angle of its 1-ring is at least `floor_angle` (radians). Returns whether it moved.
bool improve_ring_angles(RemeshContext& ctx, VertexHandle v, double floor_angle);

}  // namespace dynremesh
