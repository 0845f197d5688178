#pragma once
// How sharp a crease of D is at a given scale: the angle between the area-weighted normals of
// the two sides of an edge, each side the faces within `radius` of the edge's midpoint. A designed
// crease keeps its angle at any scale below its faces' size; a scan's noise ridge is sharp over
// one ring only and flattens as the radius grows. A coarse result (a simplification to a few
// hundred faces) needs only the creases that are sharp at its own edge length; the others would
// pin bones and corners that no collapse may remove.
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

// The angle (degrees) between the two sides' normals of interior edge e at `radius`: faces whose
// centroid lies within radius of e's midpoint, reached from e's faces without crossing e, on the
// side of e they lie (by the direction across e from one face's centroid to the other's).
double crease_angle_at_scale(const Mesh& d, EdgeHandle e, double radius);

// Clears the flags of the feature edges whose crease angle at `radius` is at most
// `angle_degrees`.
void drop_creases_flat_at_scale(const Mesh& d, std::vector<char>& feature, double angle_degrees,
                                double radius);

}  // namespace dynremesh
