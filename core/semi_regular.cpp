#include "core/semi_regular.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "core/errors.h"
#include "core/relaxation_classes.h"
#include "core/remesher.h"
#include "core/simplify.h"
#include "core/uniform_refinement.h"

namespace dynremesh {

SubdivisionScheme parse_subdivision_scheme(const std::string& name) {
  if (name == "midpoint") return SubdivisionScheme::Midpoint;
  if (name == "sqrt3") return SubdivisionScheme::Sqrt3;
  throw InputError("unknown subdivision scheme '" + name + "' (use midpoint or sqrt3)");
}

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

void validate(const SemiRegularOptions& o) {
  if (o.base_faces < 4) throw InputError("--base-faces must be at least 4");
  if (o.levels < 0) throw InputError("--levels must not be negative");
  if (o.relax_sweeps < 0) throw InputError("the relaxation sweeps must not be negative");
  const double factor = o.scheme == SubdivisionScheme::Midpoint ? 4.0 : 3.0;
  const double faces = double(o.base_faces) * std::pow(factor, o.levels);
  if (faces > double(o.max_faces)) {
    std::ostringstream msg;
    msg << "--base-faces " << o.base_faces << " with --levels " << o.levels << " would make "
        << faces << " faces (at most " << o.max_faces << ")";
    throw InputError(msg.str());
  }
}

// With bone edges a sqrt3 step cannot flip them, so sqrt3 steps come in pairs (thesis 4.3).
void validate_pairs(const SemiRegularOptions& o, bool bones) {
  if (bones && o.scheme == SubdivisionScheme::Sqrt3 && o.levels % 2 != 0)
    throw InputError(
        "--levels must be even for --scheme sqrt3 on a mesh with a skeleton (features or a "
        "boundary): bone edges may not flip, so two sqrt3 steps are applied at once (thesis 4.3)");
}

// M as a level: a compact copy with its link, skeleton and the parents of the added vertices.
SemiRegularLevel snapshot(const Remesher& r, int step, const Refinement* refinement) {
  const Mesh& m = r.mesh();
  SemiRegularLevel level;
  level.step = step;
  level.mesh = r.result();
  std::vector<int> index(m.n_vertices(), -1);
  int next = 0;
  for (auto v : m.vertices()) {
    index[v.idx()] = next++;
    level.link.push_back(r.link(v));
  }
  for (auto e : m.edges()) {
    if (!r.skeleton().is_bone(e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    level.bone_edges.emplace_back(index[m.from_vertex_handle(h).idx()],
                                  index[m.to_vertex_handle(h).idx()]);
  }
  for (auto v : m.vertices())
    if (r.skeleton().role(v) == SkeletonRole::Corner) level.corners.push_back(index[v.idx()]);
  if (refinement) {
    for (const auto& p : refinement->parents) {
      std::array<int, 3> q{};
      for (int k = 0; k < 3; ++k) q[k] = p[k] < 0 ? -1 : index[p[k]];
      level.parents.push_back(q);
    }
    level.unplaced = refinement->unplaced;
    level.refused = refinement->refused;
  }
  return level;
}

// Each vertex's ring map and the level it was built for (thesis 3.1: maps are cached and rebuilt
// only when they no longer hold what the vertex needs). A map is kept while it holds the ring,
// from sweep to sweep and into the next level, where a new vertex starts from its split
// corner's map (refine_uniformly): building maps was most of a coarse level's time. A map built
// for a coarser level spans about four times the faces its vertex now needs, and flattening a
// larger disk distorts more, so maps more than `max_age` levels old are dropped.
struct RingMaps {
  std::vector<LocalParamPtr> maps;
  std::vector<int> level;
  int current = 0;

  // Starts level `step`: drops maps too old for it.
  void begin_level(int step, int max_age) {
    current = step;
    for (std::size_t i = 0; i < maps.size(); ++i)
      if (step - level[i] > max_age) maps[i].reset();
  }
  // Takes the maps the refinement placed its new vertices in.
  void add(const Refinement& refinement, std::size_t n_vertices) {
    maps.resize(n_vertices);
    level.resize(n_vertices, current);
    for (std::size_t i = 0; i < refinement.added.size(); ++i) {
      const int v = refinement.added[i].idx();
      maps[v] = refinement.maps[i];
      level[v] = current;
      if (refinement.borrowed[i]) {
        // The map of one of its split corners: as old as that corner's.
        for (int c : refinement.parents[i])
          if (c >= 0 && maps[c] == maps[v]) level[v] = std::min(level[v], level[c]);
      }
    }
  }
};

// True when neither v nor a neighbour moved farther than tol in its latest move: v's umbrella
// sees the ring it saw when it last moved by at most tol, so it would move by about as little.
// The thesis stops the relaxation once the relaxation vectors fall below a threshold; applying
// that vertex by vertex spares the sweeps over the parts that have settled.
bool at_rest(const Remesher& r, VertexHandle v, const std::vector<double>& last_move, double tol) {
  if (!(last_move[v.idx()] <= tol)) return false;
  for (auto n : r.mesh().vv_range(v))
    if (!(last_move[n.idx()] <= tol)) return false;
  return true;
}

// Relaxation with connectivity fixed: sweeps of the umbrella over all vertices (thesis 4.3: the
// hierarchy converges in a few sweeps since each level starts close to its rest state). Each
// sweep goes class by class (relaxation_classes.h): the moves of a class are worked out on
// `threads` threads, then made in vertex order.
void relax(Remesher& r, const SemiRegularOptions& o, int threads, RingMaps& kept,
           SemiRegularLevel& level) {
  const double tol = o.relax_tolerance * mean_edge_length(r.mesh());
  const auto classes = distance2_classes(r.mesh());
  // The length of each vertex's latest move (this sweep's if it came already, else the last's).
  std::vector<double> last_move;
  last_move.assign(r.mesh().n_vertices(), std::numeric_limits<double>::infinity());
  std::vector<VertexHandle> todo;
  std::vector<PlannedMove> plans;
  for (int sweep = 0; sweep < o.relax_sweeps; ++sweep) {
    double longest = 0;
    for (const auto& members : classes) {
      todo.clear();
      for (auto v : members) {
        if (at_rest(r, v, last_move, tol))
          last_move[v.idx()] = 0;
        else
          todo.push_back(v);
      }
      plans.clear();
      plans.resize(todo.size());
      for_each_concurrently(todo.size(), threads, [&](std::size_t k) {
        const VertexHandle v = todo[k];
        // In the ring's own map, not the cached one: that must hold C(Delta) of the whole ring,
        // on a coarse M so much of D that it is often no disk, and failing to build it (growing
        // it face by face) is what a coarse level's relaxation would spend its time on.
        LocalParamPtr& map = kept.maps[v.idx()];
        auto plan_with_map = [&](const LocalParamPtr& m) {
          PlannedMove plan;  // a vertex without a map has an Unmoved plan
          plan.vertex = v;
          return m ? r.plan_relax(v, *m) : plan;
        };
        // A kept map that does not hold v's ring gives a Skipped plan (its ring does not map,
        // the test holds_ring makes), and v gets a map of its own: one mapping of the ring
        // instead of a test and then the plan's. A corner's plan maps nothing (it stays), but
        // its map is a donor at the next level (refine_uniformly): it is tested as before.
        PlannedMove plan = plan_with_map(map);
        const bool corner = r.skeleton().role(v) == SkeletonRole::Corner;
        const bool held =
            map && (corner ? holds_ring(r, *map, v) : plan.kind != PlannedMove::Kind::Skipped);
        if (!held) {
          map = ring_map(r, v);
          kept.level[v.idx()] = kept.current;
          plan = plan_with_map(map);
        }
        plans[k] = std::move(plan);
      });
      for (auto& plan : plans) {
        const VertexHandle v = plan.vertex;
        const Vec3 before = r.mesh().point(v);
        r.make_move(plan);
        last_move[v.idx()] = (r.mesh().point(v) - before).norm();
        longest = std::max(longest, last_move[v.idx()]);
      }
    }
    r.dynamic().end(Op::Move);
    level.relax_sweeps = sweep + 1;
    level.max_move = longest;
    if (longest <= tol) break;
  }
}

}  // namespace

double semi_regular_base_edge(const Mesh& d, std::size_t base_faces) {
  return edge_for_faces(surface_area(d), base_faces);
}

SemiRegularResult semi_regular(const Mesh& d, const SemiRegularOptions& o,
                               const std::function<void(const SemiRegularLevel&)>& on_level) {
  validate(o);
  const auto t0 = Clock::now();
  RemeshParams params;
  params.targets = EdgeTargets::from_length(semi_regular_base_edge(d, o.base_faces));
  params.skeleton = o.skeleton;
  Remesher r(d, params);
  validate_pairs(o, r.domain_skeleton().num_bone_edges() > 0);

  const int threads = default_threads(o.threads);
  SimplifyOptions so;
  so.faces = o.base_faces;
  so.order = o.base_order;
  so.polish.threads = threads;
  const SimplifyResult base = simplify(r, so);
  SemiRegularResult out;
  out.base_reached = base.reached;
  out.base_target_edge = base.target_edge;
  // M's skeleton decides: bones that D has but M lost (none, by the skeleton's rules) would not
  // need the paired steps.
  const bool bones = r.skeleton().num_bone_edges() > 0;
  out.two_steps_at_once = bones && o.scheme == SubdivisionScheme::Sqrt3;
  const RefinementKind kind = o.scheme == SubdivisionScheme::Midpoint ? RefinementKind::Dyadic
                              : out.two_steps_at_once                 ? RefinementKind::Triadic
                                                                      : RefinementKind::Sqrt3;
  const int per_level = out.two_steps_at_once ? 2 : 1;

  out.levels.push_back(snapshot(r, 0, nullptr));
  out.levels.back().seconds = seconds_since(t0);
  if (on_level) on_level(out.levels.back());
  RingMaps kept;
  kept.maps.resize(r.mesh().n_vertices());
  kept.level.assign(r.mesh().n_vertices(), 0);
  for (int step = per_level; step <= o.levels; step += per_level) {
    const auto t1 = Clock::now();
    kept.begin_level(step, o.map_reuse_levels);
    const Refinement refinement = refine_uniformly(r, kind, threads, kept.maps);
    const double refine_seconds = seconds_since(t1);
    kept.add(refinement, r.mesh().n_vertices());
    SemiRegularLevel pending;
    relax(r, o, threads, kept, pending);
    SemiRegularLevel level = snapshot(r, step, &refinement);
    level.refine_seconds = refine_seconds;
    level.relax_sweeps = pending.relax_sweeps;
    level.max_move = pending.max_move;
    level.seconds = seconds_since(t1);
    spdlog::debug("semi-regular step {}: {} faces, {} flips, {} unplaced, {} refused, {:.2f} s",
                  step, level.mesh.n_faces(), refinement.flips, refinement.unplaced,
                  refinement.refused, level.seconds);
    out.levels.push_back(std::move(level));
    if (on_level) on_level(out.levels.back());
  }
  return out;
}

}  // namespace dynremesh
