#pragma once
// The --features / --feature-angle pair of the commands that keep a skeleton without snapping
// (simplify, semiregular; remesh adds `snap` and says more).
#include <CLI/CLI.hpp>
#include <string>

#include "core/feature_detection.h"

namespace dynremesh::cli {

struct FeatureFlags {
  std::string features = "auto";
  double angle = kDefaultFeatureAngle;
  FeatureOptions options() const { return FeatureOptions::parse(features, angle); }
};

inline void add_feature_flags(CLI::App* sub, FeatureFlags& f) {
  sub->add_option("--features", f.features,
                  "Skeleton to keep: auto (edges sharper than --feature-angle), none (only the "
                  "boundary), or a skeleton JSON file")
      ->capture_default_str();
  sub->add_option("--feature-angle", f.angle, "Dihedral angle (degrees) of a feature")
      ->capture_default_str();
}

}  // namespace dynremesh::cli
