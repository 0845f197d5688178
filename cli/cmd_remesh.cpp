// `dynremesh remesh IN OUT`: dynamic remeshing of a mesh over itself (M0 = D), thesis Chapter 3.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli/command.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/number_list.h"
#include "core/quality.h"
#include "core/region_param.h"
#include "core/remesher.h"
#include "core/sizing_field.h"
#include "core/vertex_set_file.h"

namespace dynremesh::cli {
namespace {

// With --features snap: iterations with features off before snapping.
constexpr int kSnapAfterIterations = 3;

struct RemeshOptions {
  std::string input, output, stats;
  std::optional<double> target_edge, target_edge_rel, eps_min, eps_max;
  int iterations = 10;
  bool until_converged = false;
  bool progress = false;
  bool repair = false;
  std::string weights = "area-ratio";
  double lambda = RemeshParams{}.lambda;
  std::string features = "auto";
  double feature_angle = kDefaultFeatureAngle;
  std::string sizing, sizing_file;
  std::optional<double> tolerance, min_edge, max_edge;
  std::string region_ball, region_faces;
  std::string region_map = "local";
};

// --region-ball X,Y,Z,R or --region-faces FILE: a ball or a set of D faces (thesis 4.1).
RegionSpec region_from(const RemeshOptions& o, std::size_t num_faces) {
  RegionSpec r;
  if (!o.region_ball.empty() && !o.region_faces.empty())
    throw InputError("give either --region-ball or --region-faces, not both");
  if (!o.region_faces.empty()) r.faces = read_face_set(o.region_faces, num_faces).indices;
  if (o.region_ball.empty()) return r;
  const std::vector<double> v = parse_numbers(o.region_ball, "--region-ball", 4);
  r.center = Vec3(v[0], v[1], v[2]);
  r.radius = v[3];
  return r;
}

// Defaults of --min-edge / --max-edge for --sizing curvature, times D's mean edge length.
constexpr double kDefaultMinEdge = 0.5, kDefaultMaxEdge = 5.0;

bool has_targets(const RemeshOptions& o) {
  return o.target_edge || o.target_edge_rel || o.eps_min || o.eps_max;
}

// The sizing field of --sizing / --sizing-file, or null.
std::shared_ptr<const SizingField> sizing_from(const RemeshOptions& o, const Domain& d,
                                               const EdgeTargets* targets) {
  if (!o.sizing.empty() && !o.sizing_file.empty())
    throw InputError("give either --sizing or --sizing-file, not both");
  if (o.sizing.empty() && (o.tolerance || o.min_edge || o.max_edge))
    throw InputError("--tolerance, --min-edge and --max-edge need --sizing curvature");
  if (!o.sizing_file.empty())
    return std::make_shared<SizingField>(SizingField::from_file(o.sizing_file, d));
  if (o.sizing == "uniform") {
    if (!targets) throw InputError("--sizing uniform needs a target (--target-edge ...)");
    return std::make_shared<SizingField>(SizingField::uniform(d, targets->target()));
  }
  if (o.sizing == "curvature") {
    if (!o.tolerance) throw InputError("--sizing curvature needs --tolerance E");
    return std::make_shared<SizingField>(SizingField::curvature(
        d, *o.tolerance, o.min_edge.value_or(kDefaultMinEdge * d.mean_edge_length()),
        o.max_edge.value_or(kDefaultMaxEdge * d.mean_edge_length())));
  }
  return nullptr;
}

EdgeTargets targets_from(const RemeshOptions& o, const Domain& d) {
  const int given = o.target_edge.has_value() + o.target_edge_rel.has_value() +
                    (o.eps_min.has_value() || o.eps_max.has_value());
  if (given != 1)
    throw InputError(
        "give exactly one of --target-edge L, --target-edge-rel F, or --eps-min/--eps-max");
  if (o.target_edge) return EdgeTargets::from_length(*o.target_edge);
  if (o.target_edge_rel) return EdgeTargets::from_length(*o.target_edge_rel * d.mean_edge_length());
  if (!o.eps_min || !o.eps_max) throw InputError("--eps-min and --eps-max go together");
  return EdgeTargets::from_band(*o.eps_min, *o.eps_max);
}

void print_progress(const ChangeSet& cs, int total) {
  const int width = 30;
  const int filled = std::min(width, cs.iteration * width / std::max(1, total));
  std::fprintf(stderr, "\r[%.*s%*s] %d/%d  %zu faces  %zu splits %zu collapses %zu flips", filled,
               "##############################", width - filled, "", cs.iteration, total,
               cs.num_faces, cs.counts.splits, cs.counts.collapses, cs.counts.flips);
  std::fflush(stderr);
}

void run_remesh(const RemeshOptions& o) {
  LoadOptions load;
  load.repair = o.repair;
  LoadedMesh loaded = load_mesh(o.input, load);
  Mesh original = loaded.mesh;  // kept for the quality report
  Domain probe(loaded.mesh);
  RemeshParams params;
  // With a sizing field the global target is optional: the field's median by default.
  if (has_targets(o) || (o.sizing.empty() && o.sizing_file.empty()))
    params.targets = targets_from(o, probe);
  params.sizing = sizing_from(o, probe, has_targets(o) ? &params.targets : nullptr);
  if (!has_targets(o)) params.targets = EdgeTargets::from_length(params.sizing->median());
  params.lambda = o.lambda;
  params.region = region_from(o, loaded.mesh.n_faces());
  params.weights = o.weights == "uniform"        ? RelaxationWeights::Uniform
                   : o.weights == "covered-area" ? RelaxationWeights::CoveredArea
                                                 : RelaxationWeights::AreaRatio;
  if (!(params.lambda > 0 && params.lambda <= 1)) throw InputError("--lambda must be in (0, 1]");
  const bool snap = o.features == "snap";
  if (!snap)
    params.skeleton =
        select_features(loaded.mesh, FeatureOptions::parse(o.features, o.feature_angle));

  if (o.region_map != "local" && params.region.empty())
    throw InputError("--region-map " + o.region_map + " needs a region");
  const auto t0 = std::chrono::steady_clock::now();
  Remesher remesher(std::move(loaded.mesh), params);
  // The steps work on the region and the rings around it, not on all of M (core/region.h).
  remesher.reset_focus();
  if (o.region_map == "whole" && !remesher.use_region_map())
    std::cerr << "warning: the region has no map of its own; it relaxes in local maps\n";
  // auto: the region's map only where it keeps D's shapes (region_param.h); quietly local maps
  // otherwise, which is what auto asks for.
  if (o.region_map == "auto") remesher.use_region_map(kRegionMapMaxAnisotropy);
  Remesher::RunOptions run;
  run.max_iterations = o.iterations;
  run.until_converged = o.until_converged;
  const bool bar = o.progress && isatty(STDERR_FILENO);
  if (o.progress)
    run.progress = [&](const ChangeSet& cs) {
      if (bar) {
        print_progress(cs, o.iterations);
      } else {
        std::cerr << "iteration " << cs.iteration << ": " << cs.num_faces << " faces, "
                  << cs.counts.splits << " splits, " << cs.counts.collapses << " collapses, "
                  << cs.counts.flips << " flips, " << cs.counts.moves << " moves\n";
      }
    };
  // --features snap: a features-off remesh first (the thesis' step one), then threshold-free
  // snapping seeds the skeleton, and the remaining iterations keep it.
  int done = 0;
  std::optional<SnapReport> snapped;
  if (snap) {
    Remesher::RunOptions first = run;
    first.max_iterations = std::min(o.iterations, kSnapAfterIterations);
    first.until_converged = false;
    done = remesher.run(first);
    snapped = remesher.snap_features();
    run.max_iterations = o.iterations - done;
  }
  done += remesher.run(run);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (bar) std::cerr << "\n";

  const Mesh result = remesher.result();
  write_mesh(result, o.output);
  QualityOptions qo;
  qo.feature_angle = o.feature_angle;
  QualityReport report = quality(original, result, params.targets.target(), qo);
  nlohmann::json j = report.to_json();
  j["remesh"] = {
      {"iterations", done},
      {"converged", remesher.converged()},
      {"seconds", seconds},
      {"eps_min", params.targets.eps_min},
      {"eps_max", params.targets.eps_max},
      {"target_edge", params.targets.target()},
      {"features", o.features},
      {"region_map", params.region.empty()        ? nlohmann::json()
                     : remesher.uses_region_map() ? nlohmann::json("whole")
                                                  : nlohmann::json("local")},
      {"sizing",
       params.sizing ? nlohmann::json{{"kind", o.sizing_file.empty() ? o.sizing : "file"},
                                      {"min", *std::min_element(params.sizing->values().begin(),
                                                                params.sizing->values().end())},
                                      {"max", *std::max_element(params.sizing->values().begin(),
                                                                params.sizing->values().end())},
                                      {"median", params.sizing->median()}}
                     : nlohmann::json()},
      {"snap", snapped ? nlohmann::json{{"snapped_to_edge", snapped->snapped_to_edge},
                                        {"snapped_to_corner", snapped->snapped_to_corner},
                                        {"rounds_2d", snapped->rounds_2d},
                                        {"rounds_1d", snapped->rounds_1d},
                                        {"alignment_flips", snapped->alignment_flips},
                                        {"domain_bone_edges", snapped->bone_edges},
                                        {"domain_gap_edges", snapped->gap_edges}}
                       : nlohmann::json()},
      {"skeleton",
       {{"bone_edges", remesher.skeleton().num_bone_edges()},
        {"corners", remesher.skeleton().num_corners()}}}};
  if (!o.stats.empty()) {
    std::ofstream out(o.stats);
    if (!out) throw InputError(o.stats + ": cannot write the stats file");
    out << j.dump(2) << "\n";
  }
  std::cout << j.dump(2) << "\n";
}

void setup_remesh(CLI::App& app) {
  auto o = std::make_shared<RemeshOptions>();
  CLI::App* sub = app.add_subcommand("remesh", "Remesh IN to the target edge length, write OUT");
  sub->add_option("input", o->input, "Input mesh (obj, off, ply, stl)")->required();
  sub->add_option("output", o->output, "Output mesh (obj, off, ply)")->required();
  sub->add_option("--target-edge", o->target_edge, "Target edge length L (band 4/5 L .. 4/3 L)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--target-edge-rel", o->target_edge_rel,
                  "Target edge length as a multiple of the input's mean edge length")
      ->check(CLI::PositiveNumber);
  sub->add_option("--eps-min", o->eps_min, "Collapse edges shorter than this");
  sub->add_option("--eps-max", o->eps_max, "Split edges longer than this (> 2 eps-min)");
  sub->add_option("--iterations", o->iterations, "Maximum number of iterations")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  sub->add_flag("--until-converged", o->until_converged, "Stop early once converged");
  sub->add_option("--stats", o->stats, "Write the quality report (JSON) to this file");
  sub->add_flag("--progress", o->progress, "Show progress on stderr");
  sub->add_flag("--repair", o->repair, "Repair input defects instead of refusing the file");
  sub->add_option("--lambda", o->lambda, "Relaxation step (0, 1]")->capture_default_str();
  sub->add_option("--weights", o->weights,
                  "Umbrella weights: area-ratio (covered D area / M area, >= 1), covered-area "
                  "(the thesis), uniform")
      ->check(CLI::IsMember({"area-ratio", "covered-area", "uniform"}))
      ->capture_default_str();
  sub->add_option("--features", o->features,
                  "Skeleton to preserve: auto (edges sharper than --feature-angle), snap "
                  "(threshold-free feature snapping after a features-off start), none (only the "
                  "boundary), or a skeleton JSON file (see README)")
      ->capture_default_str();
  sub->add_option("--feature-angle", o->feature_angle,
                  "Dihedral angle (degrees) above which an edge is a feature, for --features auto")
      ->capture_default_str();
  sub->add_option("--sizing", o->sizing,
                  "Sizing field: uniform (the target everywhere) or curvature (L = sqrt(6E/k - "
                  "3E^2) clamped to [--min-edge, --max-edge], k the max |principal curvature|)")
      ->check(CLI::IsMember({"uniform", "curvature"}));
  sub->add_option("--tolerance", o->tolerance, "Chord tolerance E of --sizing curvature")
      ->check(CLI::PositiveNumber);
  sub->add_option("--min-edge", o->min_edge,
                  "Shortest target of --sizing curvature (default 0.5 x mean input edge)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--max-edge", o->max_edge,
                  "Longest target of --sizing curvature (default 5 x mean input edge)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--sizing-file", o->sizing_file,
                  "Target edge length per input vertex: text (one number per line) or JSON");
  sub->add_option("--region-ball", o->region_ball,
                  "Remesh only inside the ball X,Y,Z,R; the rest stays unchanged, the region's "
                  "border vertices fixed");
  sub->add_option("--region-faces", o->region_faces,
                  "Remesh only over these faces of IN: a file of 0-based face indices, one per "
                  "line or a JSON array; the rest stays unchanged");
  sub->add_option("--region-map", o->region_map,
                  "Relax the region in the vertices' cached local maps (default), in one map "
                  "of the whole region (thesis 4.1; local maps where it has none), or auto: in "
                  "the region's map when it keeps the shapes of the input's triangles "
                  "(anisotropy at most 1.25), else in local maps")
      ->check(CLI::IsMember({"local", "whole", "auto"}));
  sub->callback([o] { run_remesh(*o); });
}

const CommandRegistrar registrar{"remesh", setup_remesh};

}  // namespace
}  // namespace dynremesh::cli
