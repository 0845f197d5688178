#pragma once
// Concurrent relaxation by parts of M (domain decomposition). A relaxation move of v reads v's
// 1-ring and the C(Delta) of the faces around v's neighbours (vertices up to two edges away), and
// writes v, v's link and the C(Delta) of v's own ring faces (relaxation_classes.h). M's vertices
// are cut into slabs along the longest axis of the relaxed vertices' box; a vertex whose
// two-ring lies in its own slab is *inside* it, the rest form the *band*. Two vertices inside
// different slabs are at least five edges apart, so neither reads what the other's moves write:
// the slabs' insides are relaxed at the same time, each in vertex order (plans on its thread,
// the moves made one at a time through Dynamic), then the band in vertex order.
//
// Unlike vertex classes this keeps the thesis' vertex order within each slab (the sweep's
// locality and its convergence per sweep; class order cost about a quarter more on one thread,
// docs/engine.md) and changes the order only where slabs meet. The result depends on the number
// of parts (and M), never on the number of threads or their timing.
#include <span>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

struct RelaxationParts {
  std::vector<std::vector<VertexHandle>> inside;  // per slab, in the given order
  std::vector<VertexHandle> band;                 // the rest, in the given order
};

// Cuts `vertices` (live, in the order to relax them) into `parts` slabs of about equal counts
// along the longest axis of their bounding box, every vertex of m placed by the same cuts.
RelaxationParts split_into_parts(const Mesh& m, std::span<const VertexHandle> vertices, int parts);

}  // namespace dynremesh
