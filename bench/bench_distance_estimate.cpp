// The cost of the frames' sampled Hausdorff estimate (core/distance_estimate.h) next to the cost
// of an iteration, and how close it comes to the full Hausdorff distance of quality(). The service
// measures it every few iterations (server/session_distance.h); target: ≤ 5 % of the iteration
// time, amortized, on bunny at ~100k faces.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "core/distance_estimate.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/surface_sampling.h"

using namespace dynremesh;

namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynremesh_bench_distance: cost and accuracy of the per-frame Hausdorff estimate"};
  std::string mesh = std::string(DYNREMESH_BENCH_MESH_DIR) + "/bunny.off";
  double rel = 0.8;  // of D's mean edge length: bunny (69.7k faces) goes to ~108k faces
  int iterations = 8;
  int every = 4;  // the service's kDistanceEvery
  app.add_option("--mesh", mesh, "Input mesh")->capture_default_str();
  app.add_option("--target-edge-rel", rel, "Target edge / D's mean edge")->capture_default_str();
  app.add_option("--iterations", iterations, "Iterations")->capture_default_str();
  app.add_option("--every", every, "Measure every N-th iteration")->capture_default_str();
  bool active_set = false;
  app.add_flag("--active-set", active_set,
               "Active-set iterations with the service sessions' parameters (tau 0.1 L, 3 full "
               "iterations first)");
  CLI11_PARSE(app, argc, argv);
  try {
    Mesh d = load_mesh(mesh).mesh;
    RemeshParams p;
    p.targets = EdgeTargets::from_length(rel * mean_edge_length(d));
    p.active_set.enabled = active_set;
    p.active_set.tau = 0.1;  // as server/engine_params.cpp's session_active_set
    p.active_set.full_iterations = 3;
    const Mesh original = d;
    Remesher engine(std::move(d), p);
    auto t0 = std::chrono::steady_clock::now();
    const DistanceEstimator estimator(original);
    const double build_ms = ms_since(t0);
    std::printf("%s: %zu faces; D's side of the estimator built in %.1f ms\n", mesh.c_str(),
                std::size_t(original.n_faces()), build_ms);
    std::printf("%4s %8s %10s %10s %8s %10s\n", "it", "faces", "step_ms", "est_ms", "share%",
                "est_rel");
    double step_total = 0, est_total = 0;
    DistanceEstimate last;
    for (int i = 1; i <= iterations; ++i) {
      t0 = std::chrono::steady_clock::now();
      engine.step();
      const double step_ms = ms_since(t0);
      t0 = std::chrono::steady_clock::now();
      last = estimator.estimate(engine.mesh());
      const double est_ms = ms_since(t0);
      step_total += step_ms;
      est_total += est_ms;
      std::printf("%4d %8zu %10.1f %10.1f %8.1f %10.3e\n", i,
                  std::size_t(compact_copy(engine.mesh()).n_faces()), step_ms, est_ms,
                  100 * est_ms / step_ms, last.relative);
    }
    const double share = 100 * est_total / step_total;
    std::printf(
        "mean: step %.1f ms, estimate %.1f ms (%.1f %% of an iteration; every %d-th: %.1f "
        "%%)\n",
        step_total / iterations, est_total / iterations, share, every, share / every);
    // Where an estimate's time goes, on the last state.
    t0 = std::chrono::steady_clock::now();
    const AabbTree m_tree(engine.mesh());
    const double tree_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    const auto samples = sample_surface(engine.mesh(), DistanceEstimateOptions{}.result_samples, 1);
    const double sample_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    AabbTree d_tree(original);
    one_sided_distance(samples, d_tree);
    const double forward_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    one_sided_distance(probe_vertices(original, DistanceEstimateOptions{}.original_vertices),
                       m_tree);
    const double backward_ms = ms_since(t0);
    std::printf(
        "breakdown: M's tree %.1f ms, M samples %.1f ms, D's tree + M->D queries %.1f ms, "
        "D->M queries %.1f ms\n",
        tree_ms, sample_ms, forward_ms, backward_ms);
    t0 = std::chrono::steady_clock::now();
    const QualityReport q = quality(original, engine.mesh(), std::nullopt);
    std::printf(
        "full quality() in %.0f ms: Hausdorff %.3e of the diagonal (M->D %.3e, D->M "
        "%.3e); estimate %.3e (M->D %.3e, D->M %.3e), ratio %.3f\n",
        ms_since(t0), q.hausdorff / q.bbox_diagonal, q.result_to_original.max / q.bbox_diagonal,
        q.original_to_result.max / q.bbox_diagonal, last.relative,
        last.result_to_original / estimator.diagonal(),
        last.original_to_result / estimator.diagonal(),
        q.hausdorff > 0 ? last.hausdorff / q.hausdorff : 0.0);
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
