#include "core/edit_remesh.h"

#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/remesher.h"

namespace dynremesh {

Mesh remesh_edited(const Mesh& edited, const EditRemeshOptions& options) {
  if (!(options.target_edge > 0)) throw InputError("the remesh target edge must be positive");
  if (options.iterations < 0) throw InputError("the remesh iterations must not be negative");
  RemeshParams params;
  params.targets = EdgeTargets::from_length(options.target_edge);
  params.skeleton =
      select_features(edited, FeatureOptions::parse(options.features, options.feature_angle));
  Remesher remesher(edited, params);
  Remesher::RunOptions run;
  run.max_iterations = options.iterations;
  remesher.run(run);
  return remesher.result();
}

}  // namespace dynremesh
