#pragma once
// Threshold-free feature snapping (thesis 3.3.1-3.3.2): vertices of a remesh that was made with
// features off move onto D's creases and corners, guided by the hierarchical curvature field
// (curvature_field.h), and the result seeds the skeleton. No angle or curvature threshold is
// used anywhere: a vertex snaps to a local maximum of the field along one of its edges.
//
// The stages, as in 3.3.2: (2D) every free vertex looks along the edge of its 1-ring closest to
// the field's gradient (< 90 degrees), samples the field where that edge crosses D's edges, and
// snaps to the first local maximum within half the edge (the damping that keeps two vertices
// from meeting); vertices that did not snap are relaxed; repeated until no vertex snaps. (1D)
// every snapped vertex looks along its D edge towards the endpoint of higher curvature and snaps
// to a local maximum at a D vertex (a corner) within half the way to its next snapped neighbour,
// unless another vertex already sits there. Then the D edges between neighbouring snapped
// vertices become D's skeleton, snapped corners become corners, and M's skeleton is classified
// from the link (3.3.3, M0 != D). Last, edges that still cross a feature between two free
// vertices, while both opposite vertices are on it, are flipped onto it (the alignment flips).
//
// Departures: the 1D relaxation of snapped vertices along their feature is left to the remesh
// that follows (its bone vertices slide along the seeded skeleton); degenerate triangles are
// left to its sliver mending rather than released here.
#include <cstddef>

namespace dynremesh {

struct SnapOptions {
  int filter_levels = 5;  // low-pass levels of the curvature field (thesis Fig. 3.9: 2 and 5)
  int max_rounds = 10;    // of each stage, stopping earlier once nothing snaps
};

struct SnapReport {
  std::size_t snapped_to_edge = 0;
  std::size_t snapped_to_corner = 0;
  int rounds_2d = 0, rounds_1d = 0;
  std::size_t alignment_flips = 0;
  std::size_t bone_edges = 0;  // of D's skeleton seeded by the snapped vertices
  std::size_t gap_edges = 0;   // of those, closing gaps between ridge chains (ridge_closing.h)
};

}  // namespace dynremesh
