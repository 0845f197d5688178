#pragma once
// Feature fidelity (a figure of the quality report): how well the result keeps the sharp edges of
// the original. D's feature edges (dihedral angle above the feature angle) are sampled every
// 1/1000 of the bounding-box diagonal; a sample is missed when no feature edge of the result
// (dihedral above half the angle, so a crease that is kept but slightly rounded still counts)
// lies within 1/1000 of the diagonal.
//
// Beyond the definition, the samples on D's own fold-overs are counted apart as well: a
// sliver of D that lies back on its neighbour (the two faces within 10 degrees of coplanar with
// opposite orientation) gives its edges a dihedral angle near 180 degrees although the surface is
// flat there. No fold-free result can follow such an edge (it would have to fold the same way),
// so `percent_missed` (every sample, as the issue defines it) is reported next to
// `percent_missed_off_folds` (the samples on no edge of a fold face).
#include <cstddef>
#include <optional>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

struct FeatureFidelity {
  double feature_angle = 0;                // degrees
  std::size_t original_feature_edges = 0;  // edges of the original above the angle
  std::size_t result_feature_edges = 0;    // edges of the result above half the angle
  std::size_t samples = 0;
  std::size_t missed = 0;
  double percent_missed = 0;
  std::size_t fold_faces = 0;           // faces of the original lying back on a neighbour
  std::size_t fold_samples = 0;         // samples on an edge of such a face
  std::size_t fold_missed = 0;          // of those, missed
  double percent_missed_off_folds = 0;  // missed of the samples on no fold edge
  std::optional<double> max_distance;   // of the samples to the nearest feature edge (absolute)
};

// Faces of m that lie back on a neighbour: of the two faces of an edge whose dihedral angle
// exceeds `fold_angle`, the one of smaller area (the sliver that folded over).
std::vector<bool> fold_faces(const Mesh& m, double fold_angle = 170.0);

FeatureFidelity feature_fidelity(const Mesh& original, const Mesh& result, double feature_angle,
                                 double bbox_diagonal);

}  // namespace dynremesh
