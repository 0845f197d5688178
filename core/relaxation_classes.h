#pragma once
// Concurrent relaxation by vertex classes. A relaxation move of v reads v's 1-ring and the C(Delta)
// of the faces around v's neighbours, and writes v and the C(Delta) of v's own ring faces, so two
// vertices at least three edges apart never read what the other writes (relaxation.h,
// PlannedMove). A distance-2 colouring of M splits its vertices into such classes; the moves of
// a class are worked out on several threads and then made one after another in vertex order.
// This is Gauss-Seidel relaxation in class order instead of vertex order: the result depends on
// the colouring (fixed by M's connectivity), never on the number of threads or their timing.
//
// The thesis relaxes one vertex after another; this is the design for running relaxation in
// parallel (on the CPU's cores here; on a GPU the classes would be the kernel launches).
#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "core/mesh.h"
#include "core/parallel_for.h"

namespace dynremesh {

// The live vertices of m in classes such that any two vertices of a class are at least three
// edges apart: greedy colouring in vertex-id order, each vertex taking the first class that has
// no vertex within two edges of it. Vertices are in id order within each class.
std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m);
// The same for the given vertices only (in their order; two closed 1-rings meet exactly when
// their vertices are within two edges of each other).
std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m,
                                                         std::span<const VertexHandle> vertices);

// Items 0 .. n-1 in classes such that the vertex sets core(i) of any two items of a class are
// disjoint: greedy colouring in item order, each item taking the first class that has no vertex
// of its set yet. Items are in order within each class. (With core(v) = v's closed 1-ring this
// is distance2_classes.)
std::vector<std::vector<std::size_t>> disjoint_classes(
    std::size_t n, std::size_t num_vertices,
    const std::function<void(std::size_t, std::vector<VertexHandle>&)>& core);

}  // namespace dynremesh
