#pragma once
// Active-set iterations: a step relaxes and tests only the part of M where something happened.
//
// The thesis remeshes only where something changed when it is used interactively (3.1: a
// converged vertex need not be relaxed again; 4.1: region-restricted remeshing; 4.4.5: "one
// remeshing iteration" after an edit, in which only the edited part does real work). Here that
// is made a rule for every step: a vertex is *active* when it or a vertex within `rings` rings
// of it was a *seed* since the previous step; only active vertices are relaxed and only edges
// with both endpoints active are split, collapsed, flipped or mended (RemeshContext::active).
// A vertex is a seed when
//   - it moved by more than tau * L from its anchor (the position at which it last was a seed;
//     small moves thus add up, so a slow drift is not lost), L the local target edge length;
//   - connectivity changed around it (a flip's, split's or collapse's quad, a face split's
//     corners, a new vertex);
//   - D moved under it (re-lifted by Remesher::move_domain; with in_focus, only where D's faces
//     strained beyond RemeshParams::focus_strain);
//   - an edit concerned it (Remesher::set_targets, set_region, edit_skeleton, ...: activate).
// Whole-mesh convergence: the first `full_iterations` steps and every `full_sweep_every`-th step
// work on every vertex. When the set runs empty, M is checked whole: with check_slices = 1 by one
// full step; with K > 1 by a *check* of K steps, each working on its seeds plus the next 1/K
// slice of M's vertex ids (and their rings), so that no single step costs a full iteration; after
// a check in which nothing was seeded, checks are full steps again until something is (the
// drift of relaxation in slices need not fall below the convergence tolerance). Only a complete
// check may declare convergence: a full step, or K consecutive clean slice steps (check_passed).
//
// With `probe` (and check_slices = 1), the check when the set runs empty is a *probe* first: the
// step runs DCM's passes over all of M, as a full step does (their changes seed as usual), then
// asks every vertex where relaxing it would take it (relaxation_target, nothing moves) and seeds
// those it would take beyond tau * L from their anchor; if anything was seeded, the step relaxes
// only the seeds and their rings. Only when nothing was seeded does it relax all of M, and then
// it is a full step (its passes changed nothing, every vertex relaxes in id order; only some of
// the maps were built by the probe, a moment earlier): so convergence is still declared only by
// a clean full step, by its own test. The probe asks again only vertices whose 1-ring changed since
// they were last asked (`probe_reuse`): the answer is a function of v's position and link, its
// neighbours', the connectivity and coverage of its ring and of its neighbours' rings (the
// umbrella's weights), its map (kept while the ring is unchanged), its anchor and D, and every
// change to one of those clears the vertex's answer (post_move of it or a vertex within two
// edges, an operation within two edges, activate, activate_all, D moving).
//
// The probe's DCM passes visit only where something changed since DCM last passed over all of
// M (take_dcm_changes): a DCM test of edge a-b (split, collapse, flip: thesis 3.2) reads only a,
// b and their 1-rings, so it gives the answer of the last whole pass until a vertex there moves,
// is in an operation's quad or is activated. The changed vertices and two rings around them hold
// both ends of every such edge; a third ring keeps the vertices an operation there relaxes and
// flip-tests at once active, as in a whole pass. Not bit for bit a whole pass: an operation can
// enable another farther out within the same pass (a cascade), which a whole pass might take
// later in its id order and these passes leave to the next probe (the operation's quad is a
// change). So when a probe seeds nothing and its step is to be a full step, the passes run again
// over all of M first: convergence is still declared only by a full step whose passes saw all
// of M (Remesher::step).
#include <functional>
#include <vector>

#include "core/dynamic.h"

namespace dynremesh {

struct ActiveSetParams {
  bool enabled = false;  // off: every step works on all of M (the thesis' iteration)
  // A vertex that moved by more than tau * L (L the local target edge) since it last was a seed
  // seeds its neighbourhood. Measured on bunny at ~100k faces (bench/service): 0.05 keeps the
  // quality of full iterations (docs/engine.md).
  double tau = 0.05;
  int full_iterations = 3;   // the first steps work on every vertex
  int full_sweep_every = 0;  // every K-th step works on every vertex; 0: never
  int rings = 1;             // active = seeds and this many rings of neighbours around them
  // The whole-mesh check when the set runs empty, spread over this many steps (>= 1; 1: one full
  // step).
  int check_slices = 1;
  // The check when the set runs empty as a probe (see above), reusing the answers of vertices
  // whose ring did not change since (false: every vertex is asked at every probe, the tests'
  // reference).
  bool probe = false;
  bool probe_reuse = true;
  // The probe's DCM passes visit only where M changed since DCM last passed over all of it
  // (take_dcm_changes; false: over all of M at every probe, the tests' reference).
  bool probe_passes_where_changed = true;
  // Modeling drags (Remesher::move_domain): focused steps, too, work only on the active
  // vertices of the focus, and D moving seeds only the vertices re-lifted over a face strained
  // beyond RemeshParams::focus_strain (DomainChange::strained_relifted), so a region whose shape
  // barely changed is not relaxed again at every update. Off: focused steps work on all of the
  // focus and every re-lifted vertex is a seed.
  bool in_focus = false;
  // Whether the seeds D moving makes (with in_focus: the vertices over strained faces) bring
  // their `rings` rings along. Without (a modeling drag, EditRemesher), such a seed relaxes
  // alone, and brings its rings only when its relaxation moves it by more than tau L (it is then
  // a seed of the next step, as every such vertex is), so its neighbours follow where it really
  // moved. A drag's strained faces come scattered (each crosses focus_strain in its own update),
  // and their rings were most of what a step relaxed.
  bool strain_seeds_with_rings = true;
  // Throws InputError naming the bad field.
  void validate() const;
};

// Marks the vertices within `rings` rings of `front` in `marked` (indexed by vertex; the front
// itself must be marked already).
void mark_rings(const Mesh& mesh, std::vector<VertexHandle> front, int rings,
                std::vector<char>& marked);

class ActiveSet : public InfoBase {
 public:
  // length(v): the local target edge length at M vertex v (the sizing field's, or the global
  // target).
  ActiveSet(const Mesh& mesh, const ActiveSetParams& params,
            std::function<double(VertexHandle)> length);

  enum class Step {
    Full,        // every vertex
    Restricted,  // the seeds and their rings
    Slice,       // the same plus a slice of a whole-mesh check
    Probe,       // DCM over all of M, then the probe decides (take_probe_seeds)
  };
  // At the start of step number `iteration` (0-based): what this step works on; unless Full,
  // fills `active` (per vertex id, 1 = active). Either way the seeds gathered so far are used
  // up.
  Step next_step(int iteration, std::vector<char>& active);
  // After that step: whether it changed nothing (no connectivity change, every move within the
  // convergence tolerance). Returns whether a complete check of M has now passed clean: a clean
  // full step, or check_slices consecutive clean slice steps (one whole check).
  bool check_passed(Step step, bool clean);

  // The probe, after the step's DCM passes: whether v must be asked (not a seed already, not
  // answered since its ring last changed), whether moving to p takes v beyond tau * L from its
  // anchor, and that v was asked and answered p without seeding.
  bool needs_probe(VertexHandle v) const;
  bool would_seed(VertexHandle v, const Vec3& p) const;
  void mark_probed(VertexHandle v);
  // Then: the seeds gathered in this step (the passes' and the probe's) and their rings, in
  // `active`, used up: Restricted; none: Full (relax all of M; until something is seeded, the
  // next checks are full steps, as without a probe).
  Step take_probe_seeds(std::vector<char>& active);

  // Edits: v (and its rings) is active in the next step; activate_all: the next step is full.
  void activate(VertexHandle v) {
    seed(v);
    changed(v);
  }
  void activate_all() {
    all_ = true;
    probed_.assign(probed_.size(), 0);
    dcm_all_ = true;
  }
  // The probe's DCM passes (above): fills `visit` (per vertex id) with the vertices changed since
  // DCM last passed over all of M and `rings` rings around them, and forgets the changes; false
  // (visit untouched, nothing forgotten) when all of M may have changed (at the start, after
  // activate_all or D moving): then the passes must cover all of M.
  bool take_dcm_changes(int rings, std::vector<char>& visit);
  // DCM passes over all of M start: they see every change made so far.
  void forget_dcm_changes();
  const ActiveSetParams& params() const { return params_; }
  // Whether v is a seed of the next step (for tests and tools; the step adds the rings).
  bool is_seed(VertexHandle v) const {
    const auto i = static_cast<std::size_t>(v.idx());
    return i < is_seed_.size() && is_seed_[i];
  }

  void post_flip(const OpData& d) override;
  void post_split(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  void post_face_split(const OpData& d) override;
  void post_move(const OpData& d) override;
  void domain_moved(const DomainChange& change) override;

 private:
  // A seed of either kind; a vertex seeded as both is an ordinary seed (rings around it).
  enum SeedKind : char { kNoSeed = 0, kSeed = 1, kStrainSeed = 2 };
  void seed(VertexHandle v, SeedKind kind = kSeed);
  void seed_quad(const OpData& d);
  // Clears the probe's answers of v and the vertices within two edges of it (their umbrellas read
  // what changed at v).
  void forget_ring(VertexHandle v);
  // The seeds gathered since the last step that are still live; the seeds forgotten (used up);
  // `front` and `params_.rings` rings around it marked in `active` (per vertex id), but for the
  // ringless seeds.
  std::vector<VertexHandle> live_seeds() const;
  void clear_seeds();
  void mark_active(std::vector<VertexHandle> front, std::vector<char>& active) const;
  std::vector<char> probed_;  // per vertex id: answered by the probe since its ring changed
  // Something at v changed (it moved, took part in an operation, was activated): the probe's
  // answers around it are forgotten and DCM's next probe passes visit it.
  void changed(VertexHandle v) {
    forget_ring(v);
    note_dcm_change(v);
  }
  // The changes since DCM last passed over all of M: per vertex id, and listed; dcm_all_: all of
  // M may have changed. Kept only with the probe (its passes are the only reader).
  void note_dcm_change(VertexHandle v);
  std::vector<char> dcm_changed_;
  std::vector<VertexHandle> dcm_changes_;
  bool dcm_all_ = true;
  bool probe_quiet_ = false;  // a probe seeded nothing: full checks until a seed
  const Mesh& mesh_;
  ActiveSetParams params_;
  std::function<double(VertexHandle)> length_;
  // Per vertex id: the position when it last was a seed (at the start for M's first vertices;
  // a new vertex is a seed when it is made), and whether it is a seed now.
  std::vector<Vec3> anchor_;
  std::vector<char> is_seed_;  // SeedKind
  std::vector<VertexHandle> seeds_;
  // Of the seeds used up last (clear_seeds), those mark_active marks without rings (strain seeds
  // when !strain_seeds_with_rings).
  std::vector<VertexHandle> ringless_;
  bool all_ = false;
  // The whole-mesh check in slices: the next slice (-1: no check under way; check_slices: all
  // given out), the vertex count it divides (fixed for the check; later vertices are seeds when
  // made), whether no step of it has seeded anything yet, and the clean slice steps in a row.
  int slice_ = -1;
  std::size_t slice_vertices_ = 0;
  bool quiet_ = false;
  bool settled_ = false;  // a check seeded nothing: full steps until a seed
  int clean_slices_ = 0;
  void add_slice(std::vector<VertexHandle>& front);
};

class Skeleton;

// M's skeleton roles and bone edges before a skeleton edit; afterwards activate_changes seeds the
// vertices whose role changed and the ends of edges that became or stopped being bones (their
// relaxation rule and flip vetoes changed).
class SkeletonRoles {
 public:
  SkeletonRoles() = default;
  SkeletonRoles(const Mesh& mesh, const Skeleton& skeleton);
  void activate_changes(const Mesh& mesh, const Skeleton& now, ActiveSet& active) const;

 private:
  std::vector<int> roles_;   // per vertex id, SkeletonRole
  std::vector<char> bones_;  // per edge id
};

}  // namespace dynremesh
