// `dynremesh features IN OUT.json`: writes the skeleton that `remesh --features auto` would
// preserve (feature edges by dihedral angle, plus the boundary), as a sidecar a user can edit.
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/domain_skeleton.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/skeleton_file.h"

namespace dynremesh::cli {
namespace {

struct FeaturesOptions {
  std::string input, output;
  double angle = kDefaultFeatureAngle;
  bool boundary = false;
  bool repair = false;
};

void run_features(const FeaturesOptions& o) {
  LoadOptions load;
  load.repair = o.repair;
  LoadedMesh loaded = load_mesh(o.input, load);
  FeatureOptions fo;
  fo.angle_degrees = o.angle;
  const SkeletonSpec detected = select_features(loaded.mesh, fo);
  const Domain d(loaded.mesh);
  const DomainSkeleton skeleton(d, detected);
  const SkeletonSpec out = o.boundary ? skeleton.spec() : skeleton.feature_spec();
  std::size_t corners = 0;
  for (auto v : loaded.mesh.vertices()) corners += skeleton.is_corner(v.idx());
  write_skeleton_file(o.output, out, loaded.mesh.n_vertices());
  std::cout << "{\"bone_edges\": " << out.bone_edges.size() << ", \"corners\": " << corners
            << ", \"boundary_included\": " << (o.boundary ? "true" : "false") << "}\n";
}

void setup_features(CLI::App& app) {
  auto o = std::make_shared<FeaturesOptions>();
  CLI::App* sub =
      app.add_subcommand("features", "Detect feature edges of IN and write the skeleton JSON");
  sub->add_option("input", o->input, "Input mesh (obj, off, ply, stl)")->required();
  sub->add_option("output", o->output, "Skeleton file to write (JSON)")->required();
  sub->add_option("--feature-angle", o->angle, "Dihedral angle (degrees) of a feature edge")
      ->capture_default_str();
  sub->add_flag("--with-boundary", o->boundary,
                "Also list boundary edges (remesh always keeps them anyway)");
  sub->add_flag("--repair", o->repair, "Repair input defects instead of refusing the file");
  sub->callback([o] { run_features(*o); });
}

const CommandRegistrar registrar{"features", setup_features};

}  // namespace
}  // namespace dynremesh::cli
