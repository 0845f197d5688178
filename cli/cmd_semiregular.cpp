// `dynremesh semiregular IN OUTPREFIX --base-faces N --levels K --scheme midpoint|sqrt3`:
// semi-regular remeshing (thesis 4.3, core/semi_regular.h). Writes OUTPREFIX_L<step>.obj for
// every level and prints a JSON summary with each level's quality against IN.
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "cli/feature_flags.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/semi_regular.h"

namespace dynremesh::cli {
namespace {

struct SemiRegularCliOptions {
  std::string input, prefix;
  std::size_t base_faces = 0;
  int levels = 0;
  std::string scheme = "midpoint";
  std::string order = "quadric";
  FeatureFlags features;
  int relax_sweeps = 3;
  int map_reuse_levels = SemiRegularOptions{}.map_reuse_levels;
  int threads = 0;
  bool repair = false;
  bool no_quality = false;
};

nlohmann::json level_json(const SemiRegularLevel& l, const std::string& file) {
  return {{"step", l.step},
          {"file", file},
          {"vertices", l.mesh.n_vertices()},
          {"faces", l.mesh.n_faces()},
          {"bone_edges", l.bone_edges.size()},
          {"corners", l.corners.size()},
          {"seconds", l.seconds},
          {"refine_seconds", l.refine_seconds},
          {"relax_sweeps", l.relax_sweeps},
          {"max_move", l.max_move},
          {"unplaced", l.unplaced},
          {"refused", l.refused}};
}

nlohmann::json quality_json(const Mesh& d, const Mesh& m, double feature_angle) {
  QualityOptions qo;
  qo.feature_angle = feature_angle;
  const QualityReport q = quality(d, m, std::nullopt, qo);
  return {{"hausdorff_rel", q.hausdorff / q.bbox_diagonal},
          {"rms_rel", q.rms / q.bbox_diagonal},
          {"min_angle", q.result.min_angle},
          {"mean_triangle_quality", q.result.mean_triangle_quality},
          {"percent_interior_valence_6", q.result.percent_interior_valence_6},
          {"degenerate_faces", q.result.degenerate_faces},
          {"fold_overs", q.fold_overs},
          {"topology_matches", q.topology_matches}};
}

void run_semiregular(const SemiRegularCliOptions& o) {
  SemiRegularOptions so;
  so.scheme = parse_subdivision_scheme(o.scheme);
  so.base_faces = o.base_faces;
  so.levels = o.levels;
  so.relax_sweeps = o.relax_sweeps;
  so.map_reuse_levels = o.map_reuse_levels;
  so.threads = o.threads;
  so.base_order = parse_simplify_order(o.order);
  LoadOptions load;
  load.repair = o.repair;
  LoadedMesh loaded = load_mesh(o.input, load);
  FeatureOptions fo = o.features.options();
  fo.min_length = semi_regular_base_edge(loaded.mesh, so.base_faces);  // see semi_regular.h
  so.skeleton = select_features(loaded.mesh, fo);
  nlohmann::json levels = nlohmann::json::array();
  const SemiRegularResult result = semi_regular(loaded.mesh, so, [&](const SemiRegularLevel& l) {
    const std::string file = o.prefix + "_L" + std::to_string(l.step) + ".obj";
    write_mesh(l.mesh, file);
    levels.push_back(level_json(l, file));
  });
  if (!o.no_quality)
    for (std::size_t i = 0; i < result.levels.size(); ++i)
      levels[i]["quality"] = quality_json(loaded.mesh, result.levels[i].mesh, o.features.angle);
  double total = 0;
  for (const auto& l : result.levels) total += l.seconds;
  nlohmann::json j = {{"scheme", o.scheme},
                      {"two_steps_at_once", result.two_steps_at_once},
                      {"base_reached", result.base_reached},
                      {"base_target_edge", result.base_target_edge},
                      {"seconds", total},
                      {"levels", levels}};
  std::cout << j.dump(2) << "\n";
  if (!result.base_reached)
    std::cerr << "warning: the base mesh has " << result.levels[0].mesh.n_faces()
              << " faces, not within 5 % of " << o.base_faces
              << " (the skeleton or the parameterizations allow no coarser mesh)\n";
}

void setup_semiregular(CLI::App& app) {
  auto o = std::make_shared<SemiRegularCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "semiregular",
      "Semi-regular remesh of IN: a simplified base mesh refined uniformly level by level, "
      "written as OUTPREFIX_L<step>.obj");
  sub->add_option("input", o->input, "Input mesh (obj, off, ply, stl)")->required();
  sub->add_option("outprefix", o->prefix, "Prefix of the level files")->required();
  sub->add_option("--base-faces", o->base_faces, "Face count of the base mesh S_0")
      ->required()
      ->check(CLI::Range(std::size_t(4), std::size_t(1) << 40));
  sub->add_option("--levels", o->levels,
                  "Refinement steps (1-to-4 splits, or sqrt3 steps: even with a skeleton)")
      ->required()
      ->check(CLI::Range(0, 16));
  sub->add_option("--scheme", o->scheme, "midpoint (1-to-4 split) or sqrt3")
      ->check(CLI::IsMember({"midpoint", "sqrt3"}))
      ->capture_default_str();
  add_feature_flags(sub, o->features);
  sub->add_option("--order", o->order,
                  "How the base mesh is simplified: quadric or coarse-eps (see simplify)")
      ->check(CLI::IsMember({"quadric", "coarse-eps"}))
      ->capture_default_str();
  sub->add_option("--relax-sweeps", o->relax_sweeps, "Relaxation sweeps per level (at most)")
      ->check(CLI::Range(0, 100))
      ->capture_default_str();
  sub->add_option("--map-reuse-levels", o->map_reuse_levels,
                  "Levels a vertex's ring map is reused for at finer levels (0: each level builds "
                  "its own; faster with 1, the maps of coarser rings distort more)")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
  sub->add_option("--threads", o->threads,
                  "Threads for the relaxation (0: the machine's); the output is the same for any")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  sub->add_flag("--repair", o->repair, "Repair input defects instead of refusing the file");
  sub->add_flag("--no-quality", o->no_quality, "Skip the per-level quality report");
  sub->callback([o] { run_semiregular(*o); });
}

const CommandRegistrar registrar{"semiregular", setup_semiregular};

}  // namespace
}  // namespace dynremesh::cli
