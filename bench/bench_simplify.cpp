// Simplification side by side (thesis 4.2): `dynremesh simplify` (core/simplify.h, features
// auto) against OpenMesh's own Decimater with the quadric module (ModQuadricT, no error bound)
// decimating to the same face count. Both results go through the same quality report
// (core/quality.h): Hausdorff and RMS distance to the input, minimum angle, mean triangle quality
// Q, plus faces and wall time, one row per side. A program that prints figures, never a test.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/simplify.h"

using namespace dynremesh;
using json = nlohmann::json;

namespace {

struct Side {
  std::size_t faces = 0;
  double seconds = 0;
  QualityReport report;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Side run_ours(const Mesh& input, std::size_t faces, const FeatureOptions& fo, SimplifyOptions o) {
  o.faces = faces;
  const auto t0 = std::chrono::steady_clock::now();
  FeatureOptions at_scale = fo;  // as `dynremesh simplify` does: no feature shorter than L
  at_scale.min_length = simplify_target_edge(input, o);
  o.skeleton = select_features(input, at_scale);  // part of our time: the skeleton is our choice
  SimplifyResult r = simplify(input, o);
  Side s;
  s.seconds = seconds_since(t0);
  s.faces = r.faces;
  s.report = quality(input, r.mesh, std::nullopt);
  return s;
}

Side run_openmesh(const Mesh& input, std::size_t faces) {
  Mesh m = compact_copy(input);
  const auto t0 = std::chrono::steady_clock::now();
  OpenMesh::Decimater::DecimaterT<Mesh> decimater(m);
  OpenMesh::Decimater::ModQuadricT<Mesh>::Handle quadric;
  decimater.add(quadric);
  decimater.module(quadric).unset_max_err();
  decimater.initialize();
  decimater.decimate_to_faces(0, faces);
  m.garbage_collection();
  Side s;
  s.seconds = seconds_since(t0);
  s.faces = m.n_faces();
  s.report = quality(input, m, std::nullopt);
  return s;
}

constexpr const char* kHeader =
    "mesh              side        faces   time s   Hausdorff %   RMS %   min angle   mean Q   "
    "topology";

void print_row(const std::string& mesh, const char* side, const Side& s) {
  const double diag = s.report.bbox_diagonal;
  std::printf("%-17s %-10s %6zu %8.2f %13.4f %7.4f %11.2f %8.3f   %s\n", mesh.c_str(), side,
              s.faces, s.seconds, 100 * s.report.hausdorff / diag, 100 * s.report.rms / diag,
              s.report.result.min_angle, s.report.result.mean_triangle_quality,
              s.report.topology_matches ? "same" : "CHANGED");
}

json side_json(const Side& s) {
  const double diag = s.report.bbox_diagonal;
  return {{"faces", s.faces},
          {"seconds", s.seconds},
          {"hausdorff_percent", 100 * s.report.hausdorff / diag},
          {"rms_percent", 100 * s.report.rms / diag},
          {"min_angle", s.report.result.min_angle},
          {"mean_q", s.report.result.mean_triangle_quality},
          {"topology_matches", s.report.topology_matches}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Simplification: dynremesh simplify vs OpenMesh's quadric Decimater"};
  std::string mesh_dir = std::string(DYNREMESH_BENCH_MESH_DIR);
  std::string only = "bunny.off,kitten.off,fandisk.obj,fertility.off";
  std::string json_path, order = "quadric", features = "auto";
  double fraction = 0.02, feature_angle = kDefaultFeatureAngle;
  app.add_option("--meshes", mesh_dir, "Folder of the meshes")->capture_default_str();
  app.add_option("--only", only, "Comma-separated mesh names")->capture_default_str();
  app.add_option("--fraction", fraction, "Target face count as a fraction of the input's")
      ->check(CLI::Range(1e-6, 1.0))
      ->capture_default_str();
  app.add_option("--features", features, "Our skeleton: auto, none or a skeleton file")
      ->capture_default_str();
  app.add_option("--feature-angle", feature_angle, "Our skeleton's feature angle")
      ->capture_default_str();
  app.add_option("--order", order, "Our simplification order: quadric or coarse-eps")
      ->capture_default_str();
  app.add_option("--json", json_path, "Also write the figures as JSON");
  SimplifyOptions ours_options;
  app.add_option("--min-angle", ours_options.quadric.min_angle,
                 "Quadric order: smallest angle a collapse may make (degrees)")
      ->capture_default_str();
  app.add_option("--normal-turn", ours_options.quadric.max_normal_turn,
                 "Quadric order: largest turn of a triangle's normal (degrees)")
      ->capture_default_str();
  app.add_option("--boundary-weight", ours_options.quadric.boundary_weight,
                 "Quadric order: weight of the bone and boundary planes")
      ->capture_default_str();
  app.add_option("--flip-dihedral", ours_options.polish.flip_max_dihedral,
                 "Polish: flip pairs at most this far from planar (degrees)")
      ->capture_default_str();
  app.add_option("--relax-below", ours_options.polish.relax_below,
                 "Polish: relax vertices of triangles with a smaller angle (degrees)")
      ->capture_default_str();
  app.add_option("--relax-sweeps", ours_options.polish.relax_sweeps, "Polish: relaxation sweeps")
      ->capture_default_str();
  bool verbose = false;
  app.add_flag("--verbose", verbose, "Debug log of our side");
  CLI11_PARSE(app, argc, argv);
  ours_options.order = parse_simplify_order(order);
  const FeatureOptions feature_options = FeatureOptions::parse(features, feature_angle);
  if (verbose) spdlog::set_level(spdlog::level::debug);

  std::printf(
      "target: %.1f %% of the input's faces; Hausdorff and RMS in %% of the bbox "
      "diagonal; ours with --features %s (angle %.0f deg), --order %s\n",
      100 * fraction, features.c_str(), feature_angle, order.c_str());
  std::printf("%s\n%s\n", kHeader, std::string(std::strlen(kHeader), '-').c_str());
  json all = json::array();
  std::istringstream names(only);
  for (std::string name; std::getline(names, name, ',');) {
    const std::string path = mesh_dir + "/" + name;
    Mesh input;
    try {
      input = load_mesh(path).mesh;
    } catch (const std::exception& e) {
      std::printf("%-17s skipped: %s\n", name.c_str(), e.what());
      continue;
    }
    const auto n = static_cast<std::size_t>(std::lround(fraction * double(input.n_faces())));
    const Side ours = run_ours(input, n, feature_options, ours_options);
    const Side om = run_openmesh(input, n);
    print_row(name, "dynremesh", ours);
    print_row(name, "openmesh", om);
    std::printf("%-17s %-10s %6s %8.2f %13.2f %7.2f %+11.2f %+8.3f\n", name.c_str(), "ours/om", "",
                ours.seconds / om.seconds, ours.report.hausdorff / om.report.hausdorff,
                ours.report.rms / om.report.rms,
                ours.report.result.min_angle - om.report.result.min_angle,
                ours.report.result.mean_triangle_quality - om.report.result.mean_triangle_quality);
    all.push_back({{"mesh", name},
                   {"input_faces", input.n_faces()},
                   {"requested_faces", n},
                   {"dynremesh", side_json(ours)},
                   {"openmesh", side_json(om)}});
    std::fflush(stdout);
  }
  std::printf(
      "ratio row: time and distances as ours / OpenMesh (< 1: ours smaller); angle and Q "
      "as ours - OpenMesh (> 0: ours better)\n");
  if (!json_path.empty()) std::ofstream(json_path) << all.dump(2) << "\n";
  return 0;
}
