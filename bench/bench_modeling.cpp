// Modeling benchmark (thesis 4.4): prints figures, asserts nothing.
//   1. the multi-band hierarchy build for the whole of bunny.off (target < 3 s);
//   2. the remesh after an edit: approach 1's incremental update (D moved under the kept M, one
//      step in the focus) against rebuilding the remesher on the edited mesh and running one
//      step over all of it (the path edit_remesh had before);
//   3. a 20k-vertex region of igea.obj: handle updates per second, the multi-band edit alone and
//      with approach 1's incremental update after each, the two parts one after the other and
//      side by side (edit_pipeline.h).
// Usage: dynremesh_bench_modeling [--mesh-dir DIR] [--skip-igea] [--updates N]
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <deque>
#include <functional>
#include <string>

#include "core/edit_pipeline.h"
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
      "   approach 1 incremental: move D + 1 step %.3f s (%zu M vertices re-lifted, maps kept %zu, "
      "dropped %zu, %zu of %zu vertices in focus); further steps %.3f s each\n"
      "   rebuild on the edited mesh + 1 step over all of M: %.3f s  (ratio %.1fx)\n",
      setup_s, inc_s, u.move.changes.vertices_moved.size(), u.move.kept_maps, u.move.dropped_maps,
      focus, er.remesher().num_vertices(), more_s, reb_s, reb_s / inc_s);
}

// One drag of n handle updates, each followed by approach 1 (move D + 1 step), with the given
// strain tolerances (negative: off, the behaviour before maps were kept across moves).
struct DragFigures {
  double setup_s = 0, wall = 0, cpu = 0, move_s = 0, step_s = 0;
  std::size_t prepared = 0;
  std::size_t kept = 0, dropped = 0, rescaled = 0, remeasured = 0, strained = 0, focus = 0;
  std::size_t cache_hits = 0, cache_misses = 0;
  QualityReport q;
  // Over the region only (M faces whose corners all link into a D face touching the region of
  // influence; igea's own slivers elsewhere set the whole mesh's minimum): the smallest angle of
  // M and of the edited D there, and M's faces facing against D under a corner.
  double region_min_angle = M_PI, region_d_min_angle = M_PI;  // radians
  std::size_t region_faces = 0, region_folds = 0;
  // During the drag (after every update; serial runs only, outside the timings): the region's
  // smallest angle over all updates and the most faces against D after one.
  double during_min_angle = M_PI;
  std::size_t during_folds = 0;
  int pre_steps = 0;         // steps before the drag (until converged, at most the bound given)
  std::uint64_t m_hash = 0;  // of M's positions and faces after the drag (FNV-1a)
  bool pipelined = false;
};

void region_quality(const EditRemesher& er, DragFigures& d) {
  const Remesher& r = er.remesher();
  std::vector<char> in(r.domain().num_faces(), 0);
  for (int f : er.region_faces()) {
    in[f] = 1;
    const auto& c = r.domain().corners(f);
    d.region_d_min_angle =
        std::min(d.region_d_min_angle,
                 min_angle(r.domain().point(c[0]), r.domain().point(c[1]), r.domain().point(c[2])));
  }
  const Mesh& m = r.mesh();
  for (auto f : m.faces()) {
    auto it = m.cfv_iter(f);
    const VertexHandle a = *it, b = *++it, c = *++it;
    if (!in[r.link(a).face] || !in[r.link(b).face] || !in[r.link(c).face]) continue;
    ++d.region_faces;
    d.region_min_angle = std::min(d.region_min_angle, face_min_angle(m, f));
    if (!faces_like_domain(r.domain(), m.point(a), m.point(b), m.point(c), r.link(a), r.link(b),
                           r.link(c)))
      ++d.region_folds;
  }
}

std::uint64_t mesh_hash(const Mesh& m) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&h](const void* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i)
      h = (h ^ static_cast<const unsigned char*>(p)[i]) * 1099511628211ull;
  };
  for (auto v : m.vertices()) add(m.point(v).data(), 3 * sizeof(double));
  for (auto f : m.faces())
    for (auto v : m.fv_range(f)) {
      const int i = v.idx();
      add(&i, sizeof i);
    }
  return h;
}

// The steps before the drag: until the remesh of the region converged, at most `bound`.
int converge(EditRemesher& er, int bound) {
  int k = 0;
  while (k < bound && !er.remesher().converged()) {
    er.remesher().step();
    ++k;
  }
  return k;
}

void count_update(const EditRemesher::Update& u, const ChangeSet& cs, DragFigures& d) {
  d.kept += u.move.kept_maps;
  d.dropped += u.move.dropped_maps;
  d.rescaled += u.move.rescaled_faces;
  d.remeasured += u.move.remeasured_faces;
  d.strained += u.move.strained_faces;
  d.focus += cs.counts.active_vertices;
  d.cache_hits += cs.counts.cache_hits;
  d.cache_misses += cs.counts.cache_misses;
}

// The updates one after the other: the edit, then move D, then one step, each timed; the
// region's quality after every update (not timed).
void drag_serially(EditRemesher& er, MultiresEdit& edit, int n,
                   const std::function<Eigen::Matrix4d(int)>& blend, DragFigures& d) {
  double untimed_wall = 0, untimed_cpu = 0;
  const Timer with;
  for (int k = 1; k <= n; ++k) {
    const std::vector<Vec3>& p = edit.edit(blend(k));
    const Timer t;
    const EditRemesher::Update u = er.update(p, 0);
    d.move_s += t.wall_s();
    const Timer s;
    const ChangeSet cs = er.remesher().step();
    d.step_s += s.wall_s();
    count_update(u, cs, d);
    const Timer q;
    DragFigures now;
    region_quality(er, now);
    d.during_min_angle = std::min(d.during_min_angle, now.region_min_angle);
    d.during_folds = std::max(d.during_folds, now.region_folds);
    untimed_wall += q.wall_s();
    untimed_cpu += q.cpu_s();
  }
  d.wall = with.wall_s() - untimed_wall;
  d.cpu = with.cpu_s() - untimed_cpu;
}

// The same updates with the modeling part on a thread of its own (edit_pipeline.h): the edit of
// update k + 1 runs during the move of D and the step of update k.
void drag_pipelined(EditRemesher& er, MultiresEdit& edit, int n,
                    const std::function<Eigen::Matrix4d(int)>& blend, DragFigures& d) {
  std::vector<Eigen::Matrix4d> transforms;
  for (int k = 1; k <= n; ++k) transforms.push_back(blend(k));
  const Timer with;
  run_edit_pipeline(
      transforms, [&](const Eigen::Matrix4d& t) { return edit.edit(t); }, er, 1,
      [&](std::size_t, const EditRemesher::Update& u) { count_update(u, u.steps.front(), d); });
  d.wall = with.wall_s();
  d.cpu = with.cpu_s();
  d.pipelined = true;
}

DragFigures drag(const Mesh& igea, const EditRegion& region, MultiresEdit& edit, int n,
                 const std::function<Eigen::Matrix4d(int)>& blend, double mean_edge,
                 double keep_strain, double focus_strain, int relax_parts, int pre_steps,
                 bool pipelined) {
  EditRemeshOptions o;
  o.target_edge = mean_edge;
  o.keep_strain = keep_strain;
  o.focus_strain = focus_strain;
  o.relax_parts = relax_parts;
  o.prepare_maps = keep_strain >= 0;  // with every map dropped by the first move, no use
  DragFigures d;
  const Timer setup;
  EditRemesher er(igea, region, o);
  // A session that remeshed the region before the drag (as the service's sessions converge
  // before the user picks a handle): the drag then measures only what the edits cost.
  er.remesher().focus_on(er.region_faces());
  d.pre_steps = converge(er, pre_steps);
  d.setup_s = setup.wall_s();
  d.prepared = er.prepared_maps();
  if (pipelined)
    drag_pipelined(er, edit, n, blend, d);
  else
    drag_serially(er, edit, n, blend, d);
  Mesh edited = igea;
  const auto& p = edit.edit(blend(n));
  for (auto v : edited.vertices()) edited.set_point(v, p[v.idx()]);
  const Mesh m = er.remesher().result();
  d.q = quality(edited, m, mean_edge);
  region_quality(er, d);
  d.m_hash = mesh_hash(m);
  return d;
}

void print_drag(const char* label, int n, const DragFigures& d) {
  if (d.pipelined)
    std::printf(
        "   %s: %.1f updates/s wall, %.1f per CPU s; per update %.3f s wall (set-up %.2f s)\n",
        label, n / d.wall, n / d.cpu, d.wall / n, d.setup_s);
  else
    std::printf(
        "   %s: %.1f updates/s wall, %.1f per CPU s; per update %.3f s move D, %.3f s step "
        "(set-up before the drag %.2f s wall, %zu maps built)\n",
        label, n / d.wall, n / d.cpu, d.move_s / n, d.step_s / n, d.setup_s, d.prepared);
  std::printf(
      "      maps over moved faces kept %zu, rebuilt (dropped) %zu; cache hits %zu, misses %zu in "
      "the steps; covered areas rescaled %zu, measured again %zu; D faces strained into focus "
      "%zu; focus vertices per step %zu\n",
      d.kept, d.dropped, d.cache_hits, d.cache_misses, d.rescaled, d.remeasured, d.strained,
      d.focus / n);
  if (!d.pipelined)
    std::printf(
        "      during the drag (after each update): region min angle %.1f deg at worst, at most "
        "%zu faces against D\n",
        d.during_min_angle * 180 / M_PI, d.during_folds);
  std::printf(
      "      after the drag: min angle %.1f deg (the edited mesh itself: %.1f deg), %zu "
      "fold-overs, Hausdorff %.2e of the diagonal; in the region (%zu M faces): min angle %.1f "
      "deg (edited D there: %.1f deg), %zu faces against D\n",
      d.q.result.min_angle, d.q.original.min_angle, d.q.fold_overs,
      d.q.hausdorff / d.q.bbox_diagonal, d.region_faces, d.region_min_angle * 180 / M_PI,
      d.region_d_min_angle * 180 / M_PI, d.region_folds);
}

constexpr int kConvergeBound = 60;

// relax_parts: the steps' relaxation sweep in parts (EditRemeshOptions::relax_parts; --parts).
void igea_updates(const std::string& dir, int n, bool run_off, bool run_on, double keep_strain,
                  double focus_strain, int relax_parts) {
  const Mesh igea = load(dir + "/igea.obj");
  const EditRegion region = region_around(igea, 1000, 20000, 300);
  const double mean_edge = Domain(igea).mean_edge_length();
  const Timer build;
  MultiresEdit edit(igea, region);
  const double build_s = build.wall_s();
  const Vec3 lift(0, 0, 10 * mean_edge);
  const std::function<Eigen::Matrix4d(int)> blend = [&](int k) {
    return translate(lift * (double(k) / n));
  };
  const Timer alone;
  for (int k = 1; k <= n; ++k) edit.edit(blend(k));
  const double alone_wall = alone.wall_s(), alone_cpu = alone.cpu_s();

  std::printf(
      "3. igea (%zu vertices), 20k-vertex region, 300-vertex handle lifted by 10 mean edges in "
      "%d updates (hierarchy build %.2f s):\n"
      "   multi-band edit alone: %.1f updates/s wall, %.1f per CPU s (target >= 20: %s)\n"
      "   edit + approach 1 (move D + 1 step), the update rates include the edit:\n",
      igea.n_vertices(), n, build_s, n / alone_wall, n / alone_cpu,
      n / alone_cpu >= 20 ? "met" : "NOT met");
  std::fflush(stdout);
  DragFigures off, on;
  // 0 steps: the first update remeshes D's own triangulation over the region. Then a session
  // that converged before the user drags (the service's sessions do): the drag costs only what
  // the edits do.
  for (int pre : {0, kConvergeBound}) {
    if (pre > 0)
      std::printf(
          "   the same after the remesh of the region converged (at most %d steps) before the "
          "drag, as in a session that converged before the user drags:\n",
          pre);
    if (run_off) {
      off = drag(igea, region, edit, n, blend, mean_edge, -1, -1, relax_parts, pre, false);
      print_drag(
          "strain tolerances off (every map over a moved face rebuilt, every moved face in "
          "focus; covered areas rescaled all the same)",
          n, off);
      std::fflush(stdout);
    }
    if (run_on) {
      on = drag(igea, region, edit, n, blend, mean_edge, keep_strain, focus_strain, relax_parts,
                pre, false);
      char label[200];
      std::snprintf(label, sizeof label,
                    "strain tolerances on (maps kept up to %.1f %% strain, focus beyond %.1f %%), "
                    "%d steps before",
                    100 * keep_strain, 100 * focus_strain, on.pre_steps);
      print_drag(label, n, on);
      std::fflush(stdout);
      const DragFigures side = drag(igea, region, edit, n, blend, mean_edge, keep_strain,
                                    focus_strain, relax_parts, pre, true);
      print_drag(
          "the same, the edit of the next update side by side with the remesh of this one "
          "(edit_pipeline.h)",
          n, side);
      const bool same = side.m_hash == on.m_hash;
      std::printf("      the same M as one after the other: %s; target >= 20 updates/s: %s\n",
                  same ? "yes" : "NO", n / side.wall >= 20 ? "met" : "NOT met");
    }
    if (run_off && run_on)
      std::printf("   speed-up %.1fx wall, %.1fx CPU\n", off.wall / on.wall, off.cpu / on.cpu);
    std::fflush(stdout);
  }
}

}  // namespace
}  // namespace dynremesh

int main(int argc, char** argv) {
  CLI::App app{"Modeling benchmark (thesis 4.4): prints figures"};
  std::string dir = DYNREMESH_BENCH_MESH_DIR;
  bool skip_igea = false, only_igea = false;
  std::string tolerances = "both";
  double keep_strain = dynremesh::LocalParamOptions{}.keep_strain;
  double focus_strain = -1;  // set below: the maps' tolerance unless given
  int updates = 20;
  int relax_parts = dynremesh::EditRemeshOptions{}.relax_parts;
  app.add_option("--mesh-dir", dir, "Folder of the shared meshes");
  app.add_flag("--skip-igea", skip_igea, "Skip the igea figures (the slowest part)");
  app.add_flag("--only-igea", only_igea, "Only the igea figures (section 3)");
  app.add_option(
         "--tolerances", tolerances,
         "Section 3's runs: both, on (the default strain tolerances) or off (for profiling)")
      ->check(CLI::IsMember({"both", "on", "off"}));
  app.add_option("--keep-strain", keep_strain, "Section 3's map tolerance when on (default 0.05)");
  auto* focus_option =
      app.add_option("--focus-strain", focus_strain,
                     "Section 3's focus tolerance when on (default: the map tolerance)");
  app.add_option("--parts", relax_parts,
                 "Section 3: the steps' relaxation sweep in this many parts at once (0: vertex "
                 "order)")
      ->capture_default_str();
  app.add_option("--updates", updates, "Handle updates for the igea figures")
      ->check(CLI::PositiveNumber);
  bool debug = false;
  app.add_flag("--debug", debug, "Log the engine's per-step timing (spdlog debug)");
  CLI11_PARSE(app, argc, argv);
  if (focus_option->count() == 0) focus_strain = keep_strain;
  if (debug) spdlog::set_level(spdlog::level::debug);
  try {
    if (!only_igea) {
      dynremesh::hierarchy_build(dir);
      dynremesh::update_vs_rebuild(dir);
    }
    if (!skip_igea)
      dynremesh::igea_updates(dir, updates, tolerances != "on", tolerances != "off", keep_strain,
                              focus_strain, relax_parts);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dynremesh_bench_modeling: %s\n", e.what());
    return 1;
  }
  return 0;
}
