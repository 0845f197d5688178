// Semi-regular remeshing benchmark (thesis 4.3, core/semi_regular.h): the time of the whole
// hierarchy (base mesh by simplification, then each refinement level with its relaxation) and
// each level's quality against the input. Target (issue 5): bunny.off to 4 levels in under 5 s
// (the thesis: a 77k-triangle sqrt3 hierarchy with 4-5 s response times in 2004).
// With --runs N the hierarchy is built N times (the same result each time: it is deterministic)
// and the target is judged on the median total: this shared machine's speed drifts by up to
// 30 % within minutes, so one run says little about whether the target is met reliably.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <vector>

#include "bench/machine_load.h"
#include "core/errors.h"
#include "core/feature_detection.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/semi_regular.h"

using namespace dynremesh;

namespace {
// The hierarchy's time: simplification and every level's refinement and relaxation.
double total_seconds(const SemiRegularResult& r) {
  double total = 0;
  for (const auto& l : r.levels) total += l.seconds;
  return total;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynremesh_bench_semiregular: time and quality of a semi-regular hierarchy"};
  std::string mesh = std::string(DYNREMESH_BENCH_MESH_DIR) + "/bunny.off";
  std::string scheme = "midpoint", features = "auto", order = "quadric";
  std::size_t base_faces = 300;
  int levels = 4, relax_sweeps = 3, threads = 0, runs = 1;
  int map_reuse = SemiRegularOptions{}.map_reuse_levels;
  double target_seconds = 5.0;
  app.add_option("--mesh", mesh, "Input mesh")->capture_default_str();
  app.add_option("--base-faces", base_faces, "Faces of the base mesh")->capture_default_str();
  app.add_option("--levels", levels, "Refinement steps")->capture_default_str();
  app.add_option("--scheme", scheme, "midpoint or sqrt3")->capture_default_str();
  app.add_option("--features", features, "auto, none or a skeleton file")->capture_default_str();
  app.add_option("--order", order, "Base mesh: quadric or coarse-eps")->capture_default_str();
  app.add_option("--relax-sweeps", relax_sweeps, "Sweeps per level")->capture_default_str();
  double relax_tolerance = SemiRegularOptions{}.relax_tolerance;
  app.add_option("--relax-tolerance", relax_tolerance,
                 "A vertex rests once it and its neighbours moved at most this x the mean edge")
      ->capture_default_str();
  app.add_option("--map-reuse-levels", map_reuse, "Levels a ring map is reused for")
      ->capture_default_str();
  app.add_option("--threads", threads, "Relaxation threads (0: the machine's)")
      ->capture_default_str();
  app.add_option("--target-seconds", target_seconds, "Target total time")->capture_default_str();
  app.add_option("--runs", runs,
                 "Build the hierarchy this many times; the target is judged on the median total")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const Mesh d = load_mesh(mesh).mesh;
    SemiRegularOptions o;
    o.base_faces = base_faces;
    o.levels = levels;
    o.scheme = parse_subdivision_scheme(scheme);
    o.relax_sweeps = relax_sweeps;
    o.relax_tolerance = relax_tolerance;
    o.map_reuse_levels = map_reuse;
    o.threads = threads;
    o.base_order = parse_simplify_order(order);
    FeatureOptions fo = FeatureOptions::parse(features, kDefaultFeatureAngle);
    fo.min_length = semi_regular_base_edge(d, base_faces);  // as `dynremesh semiregular` does
    o.skeleton = select_features(d, fo);
    const std::string load_before = bench::machine_load();
    std::vector<double> totals;
    for (int run = 1; run < runs; ++run)  // the last run is the one reported level by level
      totals.push_back(total_seconds(semi_regular(d, o)));
    const SemiRegularResult r = semi_regular(d, o);
    std::printf("%s: %zu faces, scheme %s%s, base %zu faces requested (--order %s)\n", mesh.c_str(),
                std::size_t(d.n_faces()), scheme.c_str(),
                r.two_steps_at_once ? " (two steps at once)" : "", base_faces, order.c_str());
    std::printf("load average before the runs: %s; after: %s\n", load_before.c_str(),
                bench::machine_load().c_str());
    std::printf("%5s %8s %8s %8s %8s %6s %9s %9s %8s %7s %7s %6s %6s\n", "step", "faces", "time_s",
                "refine_s", "relax_s", "sweeps", "unplaced", "hausd_rel", "rms_rel", "min_ang",
                "mean_Q", "val6%", "folds");
    for (const auto& l : r.levels) {
      const QualityReport q = quality(d, l.mesh, std::nullopt);
      std::printf("%5d %8zu %8.3f %8.3f %8.3f %6d %9zu %9.2e %8.2e %7.2f %7.3f %6.1f %6zu\n",
                  l.step, std::size_t(l.mesh.n_faces()), l.seconds, l.refine_seconds,
                  l.step == 0 ? 0.0 : l.seconds - l.refine_seconds, l.relax_sweeps, l.unplaced,
                  q.hausdorff / q.bbox_diagonal, q.rms / q.bbox_diagonal, q.result.min_angle,
                  q.result.mean_triangle_quality, q.result.percent_interior_valence_6,
                  q.fold_overs);
    }
    const double total = total_seconds(r);
    totals.push_back(total);
    if (runs == 1) {
      std::printf("total %.3f s (target < %.1f s: %s)\n", total, target_seconds,
                  total < target_seconds ? "met" : "NOT met");
    } else {
      std::printf("totals of %d runs (s):", runs);
      for (double t : totals) std::printf(" %.3f", t);
      std::vector<double> sorted = totals;
      std::sort(sorted.begin(), sorted.end());
      const std::size_t n = sorted.size();
      const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
      const auto under =
          std::count_if(sorted.begin(), sorted.end(), [&](double t) { return t < target_seconds; });
      std::printf(
          "\nmedian %.3f s, min %.3f, max %.3f; %td of %d runs under %.1f s (target < %.1f s on "
          "the median: %s)\n",
          median, sorted.front(), sorted.back(), under, runs, target_seconds, target_seconds,
          median < target_seconds ? "met" : "NOT met");
    }
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
