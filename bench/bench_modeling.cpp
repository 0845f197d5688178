// Modeling benchmark (thesis 4.4): prints figures, asserts nothing.
//   1. the multi-band hierarchy build for the whole of bunny.off (target < 3 s);
//   2. the remesh after an edit: approach 1's incremental update (D moved under the kept M, one
//      step in the focus) against rebuilding the remesher on the edited mesh and running one
//      step over all of it (the path edit_remesh had before);
//   3. a 20k-vertex region of igea.obj: handle updates per second, the multi-band edit alone and
//      with approach 1's incremental update after each.
// Usage: dynremesh_bench_modeling [--mesh-dir DIR] [--skip-igea] [--updates N]
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <string>

#include "core/edit_remesh.h"
#include "core/io.h"
#include "core/multires.h"
#include "core/quality.h"

namespace dynremesh {
namespace {

struct Timer {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  double wall_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall).count();
  }
  double cpu_s() const { return double(std::clock() - cpu) / CLOCKS_PER_SEC; }
};

// The `count` vertices nearest to `seed` by edge hops (what scripts/edit-region writes).
std::vector<int> breadth_first(const Mesh& m, int seed, std::size_t count) {
  std::vector<char> seen(m.n_vertices(), 0);
  std::vector<int> out;
  std::deque<int> queue{seed};
  seen[seed] = 1;
  while (!queue.empty() && out.size() < count) {
    const int v = queue.front();
    queue.pop_front();
    out.push_back(v);
    for (auto n : m.vv_range(VertexHandle(v)))
      if (!seen[n.idx()]) seen[n.idx()] = 1, queue.push_back(n.idx());
  }
  return out;
}

EditRegion region_around(const Mesh& m, int seed, std::size_t roi, std::size_t handle) {
  EditRegion r;
  r.roi = breadth_first(m, seed, roi);
  r.handle.assign(r.roi.begin(), r.roi.begin() + std::min(handle, r.roi.size()));
  return r;
}

Eigen::Matrix4d translate(const Vec3& d) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 3; ++i) t(i, 3) = d[i];
  return t;
}

Mesh load(const std::string& path) { return load_mesh(path, LoadOptions{}).mesh; }

void hierarchy_build(const std::string& dir) {
  const Mesh bunny = load(dir + "/bunny.off");
  // The whole mesh is the region; the handle (300 vertices around vertex 0) is what is held.
  EditRegion region = region_around(bunny, 0, bunny.n_vertices(), 300);
  const Timer t;
  MultiresEdit edit(bunny, region);
  const double wall = t.wall_s(), cpu = t.cpu_s();
  const MultiresStats& s = edit.stats();
  std::printf(
      "1. hierarchy build, whole bunny (%zu vertices, %d levels): %.2f s wall, %.2f s CPU over "
      "all threads (target < 3 s wall: %s)\n"
      "   phases (wall): energy assembly %.2f s, level systems (cut + factor + solve, "
      "concurrent) %.2f s, normals %.2f s, detail encoding %.2f s; solver %s\n",
      bunny.n_vertices(), edit.num_levels(), wall, cpu, wall < 3 ? "met" : "NOT met", s.assemble_s,
      s.systems_s, s.normals_s, s.encode_s,
      resolve_cholesky_solver(CholeskySolver::Default) == CholeskySolver::CholmodSupernodal
          ? "CHOLMOD supernodal"
          : "SimplicialLDLT");
}

void update_vs_rebuild(const std::string& dir) {
  const Mesh bunny = load(dir + "/bunny.off");
  const EditRegion region = region_around(bunny, 1000, 3000, 150);
  const double mean_edge = Domain(bunny).mean_edge_length();
  MultiresEdit edit(bunny, region);
  EditRemeshOptions o;
  o.target_edge = mean_edge;
  const Timer setup;
  EditRemesher er(bunny, region, o);
  const double setup_s = setup.wall_s();
  const std::vector<Vec3>& p = edit.edit(translate(Vec3(0, 0, 8 * mean_edge)));

  const Timer inc;
  const EditRemesher::Update u = er.update(p, 1);
  const double inc_s = inc.wall_s();
  const std::size_t focus = er.remesher().focus_vertices().size();
  Timer more;
  er.update(p, 4);
  const double more_s = more.wall_s() / 4;

  Mesh edited = bunny;
  for (auto v : edited.vertices()) edited.set_point(v, p[v.idx()]);
  const Timer reb;
  RemeshParams params = er.remesher().params();
  Remesher rebuilt(edited, params);
  rebuilt.step();
  const double reb_s = reb.wall_s();
  std::printf(
      "2. bunny, 3000-vertex region lifted by 8 mean edges, target = mean edge:\n"
      "   remesher set-up before the edits %.2f s (once per session)\n"
      "   approach 1 incremental: move D + 1 step %.3f s (%zu M vertices re-lifted, %zu maps "
      "dropped, %zu of %zu vertices in focus); further steps %.3f s each\n"
      "   rebuild on the edited mesh + 1 step over all of M: %.3f s  (ratio %.1fx)\n",
      setup_s, inc_s, u.move.changes.vertices_moved.size(), u.move.dropped_maps, focus,
      er.remesher().num_vertices(), more_s, reb_s, reb_s / inc_s);
}

void igea_updates(const std::string& dir, int n) {
  const Mesh igea = load(dir + "/igea.obj");
  const EditRegion region = region_around(igea, 1000, 20000, 300);
  const double mean_edge = Domain(igea).mean_edge_length();
  const Timer build;
  MultiresEdit edit(igea, region);
  const double build_s = build.wall_s();
  const Vec3 lift(0, 0, 10 * mean_edge);
  auto blend = [&](int k) { return translate(lift * (double(k) / n)); };
  const Timer alone;
  for (int k = 1; k <= n; ++k) edit.edit(blend(k));
  const double alone_wall = alone.wall_s(), alone_cpu = alone.cpu_s();

  EditRemeshOptions o;
  o.target_edge = mean_edge;
  EditRemesher er(igea, region, o);
  const Timer with;
  for (int k = 1; k <= n; ++k) er.update(edit.edit(blend(k)), 1);
  const double with_wall = with.wall_s(), with_cpu = with.cpu_s();
  Mesh edited = igea;
  const auto& p = edit.edit(blend(n));
  for (auto v : edited.vertices()) edited.set_point(v, p[v.idx()]);
  const QualityReport q = quality(edited, er.remesher().result(), mean_edge);
  std::printf(
      "3. igea (%zu vertices), 20k-vertex region, 300-vertex handle, %d updates (hierarchy "
      "build %.2f s):\n"
      "   multi-band edit alone: %.1f updates/s wall, %.1f per CPU s (target >= 20: %s)\n"
      "   edit + approach 1 (move D + 1 step): %.1f updates/s wall, %.1f per CPU s; after the "
      "drag min angle %.1f deg (the edited mesh itself: %.1f deg), %zu fold-overs\n",
      igea.n_vertices(), n, build_s, n / alone_wall, n / alone_cpu,
      n / alone_cpu >= 20 ? "met" : "NOT met", n / with_wall, n / with_cpu, q.result.min_angle,
      q.original.min_angle, q.fold_overs);
}

}  // namespace
}  // namespace dynremesh

int main(int argc, char** argv) {
  CLI::App app{"Modeling benchmark (thesis 4.4): prints figures"};
  std::string dir = DYNREMESH_BENCH_MESH_DIR;
  bool skip_igea = false;
  int updates = 20;
  app.add_option("--mesh-dir", dir, "Folder of the shared meshes");
  app.add_flag("--skip-igea", skip_igea, "Skip the igea figures (the slowest part)");
  app.add_option("--updates", updates, "Handle updates for the igea figures")
      ->check(CLI::PositiveNumber);
  CLI11_PARSE(app, argc, argv);
  try {
    dynremesh::hierarchy_build(dir);
    dynremesh::update_vs_rebuild(dir);
    if (!skip_igea) dynremesh::igea_updates(dir, updates);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dynremesh_bench_modeling: %s\n", e.what());
    return 1;
  }
  return 0;
}
