#pragma once
// Floater's shape-preserving parameterization (Floater 1997, thesis ref. [21]) of a disk-like
// triangle patch: every interior vertex becomes the convex combination of its neighbours with the
// weights of the geodesic polar map of its 1-ring, and the boundary is held fixed.
#include <array>
#include <vector>

#include "core/geometry.h"

namespace dynremesh {

// positions: 3D points of the patch vertices; faces: counter-clockwise corner triples; boundary:
// 1 for boundary vertices, whose uv must already be set. Fills uv of the interior vertices.
// Returns false when the linear system cannot be solved.
bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv);

// Floater's weights of one interior vertex: p is its position, ring its neighbours in
// counter-clockwise order. Returns one weight per neighbour (non-negative, summing to 1).
std::vector<double> shape_preserving_weights(const Vec3& p, const std::vector<Vec3>& ring);

}  // namespace dynremesh
