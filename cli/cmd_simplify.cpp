// `dynremesh simplify IN OUT (--faces N | --target-edge L)`: mesh simplification with the
// remesher (thesis 4.2, core/simplify.h), the skeleton kept.
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "cli/command.h"
#include "cli/feature_flags.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/simplify.h"

namespace dynremesh::cli {
namespace {

struct SimplifyCliOptions {
  std::string input, output;
  std::optional<std::size_t> faces;
  std::optional<double> target_edge;
  FeatureFlags features;
  std::string order = "quadric";
  bool repair = false;
  bool progress = false;
};

void run_simplify(const SimplifyCliOptions& o) {
  LoadOptions load;
  load.repair = o.repair;
  LoadedMesh loaded = load_mesh(o.input, load);
  SimplifyOptions so;
  so.order = parse_simplify_order(o.order);
  so.faces = o.faces;
  so.target_edge = o.target_edge;
  // A crease shorter than the result's edges cannot be kept; on scans such short chains are
  // noise that would pin corners (FeatureOptions::min_length).
  FeatureOptions fo = o.features.options();
  fo.min_length = simplify_target_edge(loaded.mesh, so);
  so.skeleton = select_features(loaded.mesh, fo);
  if (o.progress)
    so.progress = [](int round, int iteration, std::size_t faces, double target) {
      if (round < 0)
        std::cerr << "coarsening step " << iteration;
      else
        std::cerr << "round " << round + 1 << " iteration " << iteration;
      std::cerr << ": " << faces << " faces (L = " << target << ")\n";
    };
  const auto t0 = std::chrono::steady_clock::now();
  SimplifyResult result = simplify(loaded.mesh, so);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_mesh(result.mesh, o.output);
  QualityOptions qo;
  qo.feature_angle = o.features.angle;
  nlohmann::json j = quality(loaded.mesh, result.mesh, result.target_edge, qo).to_json();
  j["simplify"] = {{"faces", result.faces},
                   {"requested_faces", o.faces ? nlohmann::json(*o.faces) : nlohmann::json()},
                   {"reached", result.reached},
                   {"order", o.order},
                   {"target_edge", result.target_edge},
                   {"coarsening_steps", result.coarsening_steps},
                   {"rounds", result.rounds},
                   {"iterations", result.iterations},
                   {"seconds", seconds}};
  std::cout << j.dump(2) << "\n";
  if (!result.reached)
    std::cerr << "warning: " << result.faces << " faces, not within 5 % of " << *o.faces
              << " (the skeleton or the parameterizations allow no coarser mesh)\n";
}

void setup_simplify(CLI::App& app) {
  auto o = std::make_shared<SimplifyCliOptions>();
  CLI::App* sub = app.add_subcommand(
      "simplify", "Simplify IN to a face count or edge length with the remesher, write OUT");
  sub->add_option("input", o->input, "Input mesh (obj, off, ply, stl)")->required();
  sub->add_option("output", o->output, "Output mesh (obj, off, ply)")->required();
  auto* faces = sub->add_option("--faces", o->faces, "Target face count (reached within 5 %)")
                    ->check(CLI::Range(std::size_t(4), std::size_t(1) << 40));
  auto* edge = sub->add_option("--target-edge", o->target_edge, "Target edge length L")
                   ->check(CLI::PositiveNumber);
  faces->excludes(edge);
  edge->excludes(faces);
  add_feature_flags(sub, o->features);
  sub->add_option("--order", o->order,
                  "quadric: half-edge collapses in quadric-error order, then angle polishing; "
                  "coarse-eps: the remesher at a coarse band (thesis 4.2)")
      ->check(CLI::IsMember({"quadric", "coarse-eps"}))
      ->capture_default_str();
  sub->add_flag("--repair", o->repair, "Repair input defects instead of refusing the file");
  sub->add_flag("--progress", o->progress, "Print each iteration's face count on stderr");
  sub->callback([o] {
    if (!o->faces && !o->target_edge) throw InputError("give --faces N or --target-edge L");
    run_simplify(*o);
  });
}

const CommandRegistrar registrar{"simplify", setup_simplify};

}  // namespace
}  // namespace dynremesh::cli
