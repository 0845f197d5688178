#pragma once
// Skeleton recovery: puts vertices of M onto parts of D's skeleton that M does not follow yet.
//
// The thesis builds M's skeleton from D's by the identity link or, for M0 != D, by classifying
// the vertices that already lie on D's bones (3.3.3); a bone added by an edit on a running remesh
// (or seeded by feature snapping with gaps) therefore only takes effect where M happens to have
// vertices on it. Beyond the thesis, recovery closes those gaps, so that a skeleton edit takes
// effect everywhere:
//   1. corners: for each corner of D with no vertex of M on it, the nearest free vertex of the M
//      triangles over it moves onto it;
//   2. bones: each free vertex whose 1-ring is crossed by a bone of D (found through C(Delta) of
//      its faces) and that lies within 0.6 of its ring's mean edge of it moves to the nearest
//      point of that bone — nearest vertices first, and a vertex whose bone point falls next to
//      a neighbour's bone point (the vertex across the bone from it) stays;
//   3. M's skeleton is classified from the link again, and edges between two free vertices whose
//      opposite vertices follow one bone are flipped onto it (as the snapping's alignment flips).
// Every move goes through move_vertex (kernel of the 1-ring, fold test, Dynamic), so it is
// refused where it would fold M; the remesh that follows spaces the new bone vertices by sliding
// them along the bone.
#include <cstddef>

#include "core/remesh_context.h"

namespace dynremesh {

class Skeleton;

struct RecoveryReport {
  std::size_t corners_placed = 0;
  std::size_t bone_vertices_placed = 0;
  std::size_t alignment_flips = 0;
};

RecoveryReport recover_skeleton(RemeshContext& ctx, Skeleton& skeleton);

}  // namespace dynremesh
