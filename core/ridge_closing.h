#pragma once
// Closing the gaps of a ridge graph on D (feature snapping's seed, thesis 3.3.2). The persistent
// ridge test (an edge's midpoint above the two vertices beside it at every filter level) fails
// next to a junction of creases, where a vertex beside the edge lies on another crease and is as
// high as the midpoint: the three chains stop one or two edges short of the junction, which then
// never becomes a corner, and M cuts the corner (fandisk: 2/3 of the samples missed after
// snapping). Beyond the thesis: from every chain end, follow the crest forward (the next edge is
// the one whose midpoint stands highest in the field, among edges less than 90 degrees from the
// chain's direction) for at most `max_edges` edges; when the walk reaches the ridge graph again,
// its edges join it. A walk that reaches nothing adds nothing, so a crease that fades out is left
// as it is: no threshold on the field decides.
#include <utility>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

class CurvatureField;

// `bones` (D vertex pairs, each an edge of D) gains the gap edges; returns how many were added.
std::size_t close_ridge_gaps(const Mesh& d, const CurvatureField& field,
                             std::vector<std::pair<int, int>>& bones, int max_edges = 3);

}  // namespace dynremesh
