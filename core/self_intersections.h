#pragma once
// Triangle-triangle intersection tests and a self-intersection count for a mesh.
#include <cstddef>

#include "core/aabb_tree.h"
#include "core/mesh.h"

namespace dynremesh {

// Whether the closed triangles (p0, p1, p2) and (q0, q1, q2) share a point (touching counts).
// Sign tests on floating-point orientation determinants, not exact predicates: cases within
// rounding of touching may go either way. Both triangles must be non-degenerate.
bool triangles_intersect(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& q0,
                         const Vec3& q1, const Vec3& q2);

// Number of unordered pairs of non-deleted, non-degenerate faces that share no vertex and
// intersect. Faces sharing a vertex or an edge always touch there, so they are not tested (a
// fold between neighbours shows up as a fold-over or a bad angle instead). Candidates come from
// `tree`, which must have been built from `mesh`.
std::size_t count_self_intersections(const Mesh& mesh, const AabbTree& tree);

}  // namespace dynremesh
