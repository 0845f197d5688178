// Region-restricted remeshing (thesis 4.1): the region relaxed in the vertices' cached local maps
// against one map of the whole region (Remesher::use_region_map, the thesis' faster path for
// small regions), side by side in one run, alternating: the time of the steps and the quality
// inside the region. Each region is a ball around a vertex of a shared mesh. The ratio that
// counts for a user is auto / local: auto takes the region's map only when it keeps D's shapes
// (region_param.h, kRegionMapMaxAnisotropy), which is where it is the faster path.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "bench/machine_load.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/region.h"
#include "core/region_param.h"
#include "core/remesher.h"

using namespace dynremesh;

namespace {

struct Ball {
  std::string mesh;
  int vertex;
  double radius;  // x the bounding box diagonal
  double target;  // x D's mean edge
};

// The regions of the README's table: a large, a small and a refined ball.
const std::vector<Ball> kBalls = {{"bunny.off", 1000, 0.05, 1.0},
                                  {"fertility.off", 500, 0.08, 0.5},
                                  {"igea.obj", 1000, 0.03, 1.0}};

struct Run {
  bool whole = false;              // the region's own map was installed
  double first_s = 0, rest_s = 0;  // the first step, and the others together
  std::size_t hits = 0, fixed_hits = 0, misses = 0;
  double q_inside = 0, min_angle_inside = 180;
  std::size_t faces_inside = 0, folds = 0;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Q and the smallest angle of the M faces with every corner inside the ball.
void quality_inside(const Mesh& m, const RegionSpec& ball, Run& run) {
  double sum = 0;
  for (auto f : m.faces()) {
    bool inside = true;
    for (auto v : m.fv_range(f))
      inside = inside && (m.point(v) - *ball.center).norm() <= ball.radius;
    if (!inside) continue;
    const FaceFigures ff = face_figures(m, f);
    sum += ff.quality;
    ++run.faces_inside;
    if (ff.min_angle) run.min_angle_inside = std::min(run.min_angle_inside, *ff.min_angle);
  }
  run.q_inside = sum / std::max<std::size_t>(run.faces_inside, 1);
}

enum class MapKind { Local, Whole, Auto };

Run remesh_ball(const Mesh& d, const RemeshParams& p, MapKind kind, int iterations) {
  Run run;
  Remesher r(d, p);
  r.reset_focus();
  if (kind == MapKind::Whole) run.whole = r.use_region_map();
  if (kind == MapKind::Auto) run.whole = r.use_region_map(kRegionMapMaxAnisotropy);
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const ChangeSet cs = r.step();
    (i == 0 ? run.first_s : run.rest_s) += seconds_since(t0);
    run.hits += cs.counts.cache_hits;
    run.fixed_hits += cs.counts.fixed_map_hits;
    run.misses += cs.counts.cache_misses;
  }
  const Mesh m = r.result();
  quality_inside(m, p.region, run);
  run.folds = quality(d, m, std::nullopt).fold_overs;
  return run;
}

void print_run(const char* label, const Run& r) {
  std::printf(
      "  %-6s %s first %.3f s, steps 2.. %.3f s; relaxations %zu (whole map %.0f %%), "
      "cache misses %zu; inside %zu faces, Q %.4f, min angle %.2f; folds %zu\n",
      label, r.whole ? "(its own map)" : "(local maps)", r.first_s, r.rest_s, r.hits + r.misses,
      100.0 * r.fixed_hits / std::max<std::size_t>(r.hits + r.misses, 1), r.misses, r.faces_inside,
      r.q_inside, r.min_angle_inside, r.folds);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynremesh_bench_region: a region in local maps against one map of its own"};
  std::string dir = DYNREMESH_BENCH_MESH_DIR;
  int iterations = 10, runs = 3;
  app.add_option("--mesh-dir", dir, "Folder of the shared meshes")->capture_default_str();
  app.add_option("--iterations", iterations, "Steps per remesh")->capture_default_str();
  app.add_option("--runs", runs, "Alternating runs of each kind")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    std::printf("load before the runs: %s\n", bench::machine_load().c_str());
    for (const Ball& b : kBalls) {
      const Mesh d = load_mesh(dir + "/" + b.mesh).mesh;
      const Domain dom(d);
      RemeshParams p;
      p.targets = EdgeTargets::from_length(b.target * dom.mean_edge_length());
      p.region.center = d.point(VertexHandle(b.vertex));
      p.region.radius = b.radius * dom.bbox_diagonal();
      const std::vector<int> faces = region_faces(dom, p.region);
      const LocalParamResult map = build_region_map(dom, faces);
      std::printf(
          "%s, ball of %.2f x the diagonal at vertex %d (%zu D faces), L = %.1f x mean "
          "edge, %d steps; the region's map: anisotropy %.3f (auto takes it up to %.2f)\n",
          b.mesh.c_str(), b.radius, b.vertex, faces.size(), b.target, iterations,
          map.param ? map_anisotropy(dom, *map.param) : 0.0, kRegionMapMaxAnisotropy);
      std::vector<double> local_s, whole_s, auto_s;
      for (int k = 0; k < runs; ++k) {
        const Run local = remesh_ball(d, p, MapKind::Local, iterations);
        const Run whole = remesh_ball(d, p, MapKind::Whole, iterations);
        const Run chosen = remesh_ball(d, p, MapKind::Auto, iterations);
        print_run("local", local);
        print_run("whole", whole);
        print_run("auto", chosen);
        local_s.push_back(local.first_s + local.rest_s);
        whole_s.push_back(whole.first_s + whole.rest_s);
        auto_s.push_back(chosen.first_s + chosen.rest_s);
      }
      auto median = [](std::vector<double>& s) {
        std::sort(s.begin(), s.end());
        return s[s.size() / 2];
      };
      const double lm = median(local_s), wm = median(whole_s), am = median(auto_s);
      std::printf(
          "  median steps: local %.3f s, whole %.3f s, auto %.3f s; whole / local %.2f, auto / "
          "local %.2f\n",
          lm, wm, am, wm / lm, am / lm);
    }
    std::printf("load after the runs: %s\n", bench::machine_load().c_str());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
