#pragma once
// The parameterization of a modeling region (thesis 4.4.5, approach 2). Instead of the small
// local maps of approach 1, the region where the user edits gets one map, made before the edits
// and kept while D moves: D's boundary of the region is projected to a 2D polygon (its fitting
// plane), and the interior D vertices are placed with the same relaxation operator that then
// remeshes M, i.e. at the fixed point p_i = sum_j w_j p_j / sum_j w_j of the weighted umbrella
// over D's neighbours, solved directly (sparse LU) instead of by iterating. With M = D the
// relaxation therefore finds every vertex at its equilibrium: M does not move until an edit
// changes D's areas (the weights) or lengths (DCM).
//
// Where the thesis is silent: when the projected polygon is far from convex the map can fold;
// then the boundary goes on a circle by chord length (always one-to-one for positive weights,
// Tutte), as the local maps do.
#include <functional>
#include <span>

#include "core/domain.h"
#include "core/local_param.h"

namespace dynremesh {

// The relaxation weight of D vertex j as a neighbour while M = D (1 for the default weights).
using VertexWeight = std::function<double(int d_vertex)>;

// Throws InputError for a face out of range or listed twice, faces that are no topological disk,
// or a map that folds even with the circle boundary.
LocalParamPtr build_region_param(const Domain& d, std::span<const int> faces,
                                 const VertexWeight& weight);

// The map of a region for region-restricted remeshing (thesis 4.1: "the user-defined regions are
// often small enough to allow the parameterization of a whole region over the plane"). Unlike
// build_region_param's map it need not hold M = D still, so it is made like a vertex's local
// map, only larger: grown from the region's faces (nearest centroids first, around the region's
// area-weighted centre) until the faces form a disk, which closes the holes and pinches a ball's
// face set may have (a ball's faces are those with a corner inside, so its rim is ragged), and
// parameterized the same way (a projection when the normal cone is narrow, otherwise Floater's
// shape-preserving map, the circle boundary when that folds). Where the thesis is silent: the
// umbrella-equilibrium placement of approach 2 distorts a curved region as a whole (bunny, a
// 4053-face ball, 10 steps: min angle 14.6 degrees inside against 31.0 with local maps); the
// shape-preserving one gives the local maps' quality (30.8 degrees, Q 0.869 against 0.868).
// Status TooLarge beyond kMaxRegionMapFaces faces, NotDisk when growing does not make a disk.
inline constexpr int kMaxRegionMapFaces = 20000;
LocalParamResult build_region_map(const Domain& d, std::span<const int> faces);

// How far a map is from keeping the shapes of D's triangles: the area-weighted mean, over its
// faces, of the ratio of the larger to the smaller singular value of the affine map from the
// plane to D (1 when every face keeps its shape up to scale). Relaxation in a map makes M
// isotropic in the plane; the area weights undo the map's change of scale, not of shape, so a
// triangle of M is stretched by about this ratio on D, and DCM and the sliver mending repair it.
double map_anisotropy(const Domain& d, const LocalParam& map);

// Where the thesis is silent on when a region is "small enough" for one map: when its map keeps
// the shapes (map_anisotropy at most this). The benchmark's balls: igea's 1.007 (a projection;
// its steps 0.85x the local maps' time), bunny's 1.143 (0.99x), fertility's 1.478 (1.14x, more
// sliver mending in its M). Remesher::use_region_map's `max_anisotropy` for
// `remesh --region-map auto`.
inline constexpr double kRegionMapMaxAnisotropy = 1.25;

}  // namespace dynremesh
