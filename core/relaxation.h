#pragma once
// Vertex relaxation (thesis 3.1): the weighted 2D umbrella operator, evaluated in the vertex's
// local parameterization and lifted back to D through the link.
#include "core/remesh_context.h"

namespace dynremesh {

enum class RelaxOutcome { Moved, Unmoved, Vetoed, Skipped };

// One relaxation of v: p <- p + lambda U(p). The move is restricted to the kernel of v's 1-ring
// in the parameter plane and to the local domain; a move that would fold a triangle of M in 3D is
// halved up to params.max_step_halvings times, then v keeps its place (Vetoed). Skipped: no
// valid local parameterization this time. Boundary vertices slide along D's boundary only.
RelaxOutcome relax_vertex(RemeshContext& ctx, VertexHandle v);

}  // namespace dynremesh
