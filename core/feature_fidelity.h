#pragma once
// Feature fidelity (a figure of the quality report): how well the result keeps the sharp edges of
// the original. D's feature edges (dihedral angle above the feature angle) are sampled every
// 1/1000 of the bounding-box diagonal; a sample is missed when no feature edge of the result
// (dihedral above half the angle, so a crease that is kept but slightly rounded still counts)
// lies within 1/1000 of the diagonal.
#include <cstddef>
#include <optional>

#include "core/mesh.h"

namespace dynremesh {

struct FeatureFidelity {
  double feature_angle = 0;                // degrees
  std::size_t original_feature_edges = 0;  // edges of the original above the angle
  std::size_t result_feature_edges = 0;    // edges of the result above half the angle
  std::size_t samples = 0;
  std::size_t missed = 0;
  double percent_missed = 0;
  std::optional<double> max_distance;  // of the samples to the nearest feature edge (absolute)
};

FeatureFidelity feature_fidelity(const Mesh& original, const Mesh& result, double feature_angle,
                                 double bbox_diagonal);

}  // namespace dynremesh
