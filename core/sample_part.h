#pragma once
// A small CAD-like part made in code, the sample the README's run command remeshes: an L-shaped
// bracket (an extruded L polygon) with sharp edges and the long, skinny cap triangles that CAD
// exporters produce, so that remeshing visibly improves it.
#include "core/mesh.h"

namespace dynremesh {

// The bracket with its caps fan-triangulated and its sides split `side_segments` times along the
// extrusion. Closed, oriented outward, genus 0.
Mesh make_bracket(int side_segments = 4);

}  // namespace dynremesh
