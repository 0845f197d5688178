// `dynremesh quality ORIGINAL RESULT`: compare a remeshed surface against its original and print
// the quality report (element shape, valence, edge lengths, distances, normals, topology).
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli/command.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/quality.h"

namespace dynremesh::cli {
namespace {

struct QualityCommandOptions {
  std::string original;
  std::string result;
  std::optional<double> target_edge;
  bool json = false;
  bool self_intersections = false;
};

template <typename... Args>
std::string format(const char* fmt, Args... args) {
  char buffer[256];
  std::snprintf(buffer, sizeof buffer, fmt, args...);
  return buffer;
}

// One line per figure, original and result side by side where both exist.
std::string summary(const QualityReport& r) {
  std::string out;
  const auto row = [&out](const char* name, double original, double result) {
    out += format("  %-34s %14.6g %14.6g\n", name, original, result);
  };
  const ElementQuality& o = r.original;
  const ElementQuality& s = r.result;
  out += format("  %-34s %14s %14s\n", "", "original", "result");
  row("faces", double(o.faces), double(s.faces));
  row("vertices", double(o.vertices), double(s.vertices));
  row("degenerate faces", double(o.degenerate_faces), double(s.degenerate_faces));
  row("min angle (deg)", o.min_angle, s.min_angle);
  row("max angle (deg)", o.max_angle, s.max_angle);
  row("mean min angle (deg)", o.mean_min_angle, s.mean_min_angle);
  row("% faces with min angle < 30", o.percent_min_angle_below_30, s.percent_min_angle_below_30);
  row("min triangle quality Q", o.min_triangle_quality, s.min_triangle_quality);
  row("mean triangle quality Q", o.mean_triangle_quality, s.mean_triangle_quality);
  row("% interior vertices valence 6", o.percent_interior_valence_6, s.percent_interior_valence_6);
  row("% boundary vertices valence 4", o.percent_boundary_valence_4, s.percent_boundary_valence_4);
  row("mean |valence - 6| (interior)", o.mean_interior_valence_deviation,
      s.mean_interior_valence_deviation);
  row("mean edge length", o.mean_edge_length, s.mean_edge_length);
  row("edge length CV", o.edge_length_cv, s.edge_length_cv);
  if (r.target_edge)
    row("% edges in [4/5 L, 4/3 L]", o.percent_edges_in_target_band.value_or(0.0),
        s.percent_edges_in_target_band.value_or(0.0));
  row("Euler characteristic", double(r.original_topology.euler_characteristic),
      double(r.result_topology.euler_characteristic));
  row("boundary loops", double(r.original_topology.boundary_loops),
      double(r.result_topology.boundary_loops));
  row("components", double(r.original_topology.components), double(r.result_topology.components));
  if (r.result_topology.self_intersections)
    row("self-intersecting face pairs", double(r.original_topology.self_intersections.value_or(0)),
        double(*r.result_topology.self_intersections));
  out += std::string("  topology ") + (r.topology_matches ? "matches" : "DIFFERS") + "\n";

  const double diag = r.bbox_diagonal > 0.0 ? r.bbox_diagonal : 1.0;
  out += format("  distance (original bbox diagonal %.6g):\n", r.bbox_diagonal);
  out += format("    Hausdorff %.6g (%.6g of diagonal)\n", r.hausdorff, r.hausdorff / diag);
  out += format("    RMS       %.6g (%.6g of diagonal)\n", r.rms, r.rms / diag);
  out += format("    result->original max %.6g, mean %.6g, rms %.6g\n", r.result_to_original.max,
                r.result_to_original.mean, r.result_to_original.rms);
  out += format("    original->result max %.6g, mean %.6g, rms %.6g\n", r.original_to_result.max,
                r.original_to_result.mean, r.original_to_result.rms);
  out += format("  normal deviation (deg): mean %.6g (area-weighted), max %.6g\n",
                r.mean_normal_deviation, r.max_normal_deviation);
  out += format("  fold-overs %zu\n", r.fold_overs);
  return out;
}

void setup_quality(CLI::App& app) {
  auto options = std::make_shared<QualityCommandOptions>();
  CLI::App* sub = app.add_subcommand(
      "quality", "Compare a remeshed RESULT against its ORIGINAL and print the quality report");
  sub->add_option("original", options->original, "Original mesh file")->required();
  sub->add_option("result", options->result, "Remeshed mesh file")->required();
  sub->add_option("--target-edge", options->target_edge,
                  "Target edge length L: also report the share of edges in [4/5 L, 4/3 L]")
      ->check(CLI::PositiveNumber);
  sub->add_flag("--json", options->json, "Print the report as JSON");
  sub->add_flag("--self-intersections", options->self_intersections,
                "Also count intersecting pairs of non-adjacent faces (slower)");
  sub->callback([options] {
    const LoadedMesh original = load_mesh(options->original);
    const LoadedMesh result = load_mesh(options->result);
    QualityOptions quality_options;
    quality_options.self_intersections = options->self_intersections;
    const QualityReport report =
        quality(original.mesh, result.mesh, options->target_edge, quality_options);
    if (options->json)
      std::cout << report.to_json().dump(2) << "\n";
    else
      std::cout << summary(report);
  });
}

const CommandRegistrar registrar{"quality", setup_quality};

}  // namespace
}  // namespace dynremesh::cli
