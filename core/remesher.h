#pragma once
// The dynamic remesher (thesis Chapter 3): M floats on the fixed domain D through the link, is
// relaxed in local parameterizations and adapted by DCM, one iteration per step(). Everything a
// session needs between iterations is held here, so targets may change between steps, and so may
// D's vertex positions (modeling with changing connectivity, thesis 4.4.5: move_domain).
#include <array>
#include <atomic>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <span>

#include "core/active_set.h"
#include "core/change_set.h"
#include "core/coverage.h"
#include "core/domain.h"
#include "core/dynamic.h"
#include "core/element_counts.h"
#include "core/feature_snapping.h"
#include "core/focus_members.h"
#include "core/fold_split.h"
#include "core/link_upkeep.h"
#include "core/param_cache.h"
#include "core/relaxation.h"
#include "core/remesh_context.h"
#include "core/remesh_params.h"
#include "core/skeleton.h"
#include "core/skeleton_recovery.h"
#include "core/valence_store.h"

namespace dynremesh {

class Remesher {
 public:
  // Start with M = D and the identity link.
  Remesher(Mesh domain, RemeshParams params);
  // Start from an arbitrary M0 attached to D by the given link (one point per M0 vertex, by
  // index). M0's positions are replaced by the lifted link points. Throws InputError when a
  // link point is invalid or the sizes differ.
  Remesher(Mesh domain, Mesh m0, const std::vector<LinkPoint>& link, RemeshParams params);
  ~Remesher();
  Remesher(const Remesher&) = delete;
  Remesher& operator=(const Remesher&) = delete;

  // One iteration: splits, collapses, flips, then a relaxation sweep over all vertices in index
  // order (with RemeshParams::active_set on, only over the active vertices and the edges between
  // them, active_set.h). Returns exactly what changed.
  ChangeSet step();

  struct RunOptions {
    int max_iterations = 10;
    bool until_converged = false;  // stop early once converged()
    std::function<void(const ChangeSet&)> progress;
    const std::atomic<bool>* cancel = nullptr;  // checked between iterations
  };
  // Relaxes one vertex now (the building block of step(); for tests and interactive tools).
  RelaxOutcome relax(VertexHandle v);
  // The same in a given local map instead of v's cached one (relax_vertex_in).
  RelaxOutcome relax(VertexHandle v, const LocalParam& param);
  // relax(v, param) in two halves (relaxation.h, PlannedMove): plan_relax only reads, and may run
  // concurrently for vertices three edges apart while nothing changes M; make_move makes the
  // planned move.
  PlannedMove plan_relax(VertexHandle v, const LocalParam& param);
  // The same for move(v, choose, param).
  PlannedMove plan_move(VertexHandle v, const MoveChooser& choose, const LocalParam& param);
  RelaxOutcome make_move(PlannedMove& plan);
  // Moves v to the link point `choose` picks in v's local map, checked like a relaxation move
  // (kernel, fold test) and kept up to date in C(Delta); for tools that place vertices
  // themselves, e.g. the subdivision points of semi-regular refinement.
  RelaxOutcome move(VertexHandle v, const MoveChooser& choose);
  // strict_fold_test = false: the fold test against the corners' mean normal (as the sliver
  // mending uses), for a vertex that must leave a degenerate place where noisy D normals under a
  // coarse triangle would refuse every point.
  RelaxOutcome move(VertexHandle v, const MoveChooser& choose, const LocalParam& param,
                    bool strict_fold_test = true);

  // Runs steps; returns the number of iterations done.
  int run(const RunOptions& options);

  bool converged() const { return converged_; }
  int iteration() const { return iteration_; }
  void set_targets(const EdgeTargets& targets);  // validated; takes effect at the next step
  // RemeshParams::relax_after_collapse, between steps.
  void set_relax_after_collapse(bool on) { params_.relax_after_collapse = on; }
  // RemeshParams::crease_chord_tolerance, between steps.
  void set_crease_chord_tolerance(double t) { params_.crease_chord_tolerance = t; }
  void set_follow_thin_parts(bool on) { params_.follow_thin_parts = on; }
  // The point of D nearest to a point (AABB tree of D, built on first use, dropped when D moves).
  AabbTree::Hit closest_on_domain(const Vec3& p) { return nearest_->closest_point(p); }
  // Replaces the region (thesis 4.1) between steps; empty: all of D. Throws InputError (from
  // RegionSpec::validate) and changes nothing for a bad region.
  void set_region(const RegionSpec& region);
  const RemeshParams& params() const { return params_; }
  // The active set (RemeshParams::active_set); null when it is off.
  const ActiveSet* active_set() const { return active_set_.get(); }

  const Domain& domain() const { return domain_; }
  const Mesh& mesh() const { return mesh_; }  // may contain deleted elements (stable ids)
  const LinkPoint& link(VertexHandle v) const { return mesh_.property(link_, v); }
  // M's skeleton (bone edges, bone and corner vertices) and the one on D it follows.
  const Skeleton& skeleton() const { return *skeleton_; }
  Skeleton& skeleton() { return *skeleton_; }
  const DomainSkeleton& domain_skeleton() const { return *domain_skeleton_; }
  // Edits of D's skeleton between steps (D vertex indices; thesis 3.3.3: the user may change the
  // skeleton during the remeshing). M's skeleton is then derived again from the link: vertices of
  // M on D's bones are classified by reachability. A bone added where M has no vertices on it
  // takes effect only where M has (snapping would put them there). Throws InputError naming a
  // pair that is not an edge of D or an index out of range; nothing is changed then.
  // Returns what skeleton recovery (skeleton_recovery.h) placed and flipped.
  RecoveryReport edit_skeleton(const SkeletonSpec& add, const SkeletonSpec& remove);
  // Threshold-free feature snapping (feature_snapping.h) on the current M; seeds the skeleton.
  SnapReport snap_features(const SnapOptions& options = {});
  Hub& hub() { return hub_; }  // register further clients (skeleton, delta recorder, ...)
  Dynamic& dynamic() { return dynamic_; }
  std::size_t num_vertices() const;
  std::size_t num_faces() const;

  // A compact copy of M with no deleted elements and no engine properties, for output.
  Mesh result() const;

  // The engine state by reference, for strategies that run their own operators between steps
  // (quadric_coarsen.h). Every connectivity change must still go through dynamic().
  RemeshContext context();
  // Measures C(Delta) of every face again (in a map around its corners), e.g. after a strategy's
  // collapses left the unions of the sets they replaced. The faces are measured on up to `threads`
  // threads (each in a map of its own); the result is the same for any count.
  void measure_all_coverage(int threads = 1);
  // Stops keeping C(Delta) up to date (CoverageStore::pause) until the next
  // measure_all_coverage, which measures every face and resumes: for strategies whose operators
  // read no coverage and which measure every face after them anyway. No relaxation may run
  // in between (its area weights would read the stale sets).
  void pause_coverage();

  // --- Modeling with changing connectivity (thesis 4.4.5) ---
  struct DomainMoveReport {
    ChangeSet changes;                 // the re-lifted M vertices, as vertices_moved
    std::size_t moved_vertices = 0;    // D vertices whose position changed
    std::size_t changed_faces = 0;     // D faces with a moved corner
    std::size_t dropped_maps = 0;      // cached local maps dropped: their faces strained too much
    std::size_t kept_maps = 0;         // cached local maps over moved faces, kept
    std::size_t remeasured_faces = 0;  // M faces whose covered area was measured again
    std::size_t rescaled_faces = 0;    // M faces whose covered area was rescaled (shares)
    std::size_t strained_faces = 0;    // moved D faces strained beyond focus_strain: the focus
  };
  // Approach 1: an edit of D's vertex positions, in place (D's connectivity stays). M keeps its
  // link, so the M vertices over moved faces are re-lifted; D's normals, areas and extent are
  // refreshed (Domain::move_vertices); the Hub clients update what they derived from the old
  // geometry (DomainChange): local maps are kept unless their faces strained beyond
  // LocalParamOptions::keep_strain, covered areas over moved faces are rescaled from their shares
  // (measured again only without shares). The moved faces strained beyond
  // RemeshParams::focus_strain since they were last focused join the focus, so the following
  // steps relax and adapt only the M vertices within focus_rings() rings of them: only where the
  // edit changed D's shape does real work (a rigid motion of the region: none). A position equal
  // to the current one is no move, so an identity edit changes nothing.
  // Throws InputError (nothing changed) for a bad index, a repeated index or a non-finite
  // position.
  DomainMoveReport move_domain(std::span<const int> vertices, std::span<const Vec3> positions);

  // The focus of the steps: M vertices whose link face is a focus face of D, and focus_rings()
  // rings of neighbours around them; with a region, only those inside it (outside, the guard
  // refuses every change). focus_on adds D faces and turns focusing on (an empty focus means
  // steps do nothing). reset_focus drops what edits added and returns the steps to their whole
  // scope: the region's D faces (region_faces, region.h) when there is a region, so the steps
  // work on the vertices inside it instead of planning all of M for the guard to refuse; all of
  // M (unfocused) without one. A new Remesher, and one after set_region, keeps its focus until
  // reset_focus (modeling's EditRemesher focuses it on edits alone).
  void focus_on(std::span<const int> d_faces);
  void reset_focus();
  bool focused() const { return focused_; }
  int focus_rings() const { return focus_rings_; }
  void set_focus_rings(int rings);  // >= 0; default 2 (the moved faces' M vertices change shape
                                    // up to two rings out: their faces, and those faces' angles)
  // The M vertices the next step would work on (all live vertices when not focused).
  std::vector<VertexHandle> focus_vertices() const;
  // Whether v is one of focus_vertices(), asked of one vertex (a focused step asks its active
  // set's few seeds instead of marking the whole focus): v is live and, when focused, a vertex
  // over a focus face lies within focus_rings() edges of it and v is inside the region if any.
  bool in_focus(VertexHandle v) const;
  // Builds the cached local maps of the M vertices over the given D faces and focus_rings()
  // rings around them, moving nothing (e.g. before a drag of a region: maps kept across the moves
  // then need not all be built during the first update). Returns the maps built.
  std::size_t prepare_maps(std::span<const int> d_faces);

  // Approach 2: one parameterization of the modeling region (D faces forming a disk), made now
  // on D's current geometry and kept when D moves, installed as the fixed map of the
  // parameterization cache (region_param.h). Vertices whose ring lies in it relax there; with M
  // still equal to D it is the relaxation's equilibrium, so M does not move until D does.
  // Throws InputError when the faces are no disk or their map folds.
  void use_region_parameterization(std::span<const int> d_faces);
  // Region-restricted remeshing in one map of the whole region (thesis 4.1: small regions can be
  // parameterized over the plane as a whole, so no local maps need updating; region_param.h,
  // build_region_map) instead of the vertices' cached local maps. Built on region_faces() of
  // the current region, installed as the cache's fixed map, and built again by every later
  // set_region. Returns whether a map was installed; false without a region or when its faces
  // have no disk map (not a disk even after closing holes, larger than kMaxRegionMapFaces): the
  // steps then relax in local maps, as without it. With `max_anisotropy` (region_param.h,
  // map_anisotropy; kRegionMapMaxAnisotropy for remesh --region-map auto) a map that stretches
  // D's triangles more is not installed either: the region keeps its local maps, as for a region
  // with none. Measured (README, dynremesh_bench_region): 0.83-0.92x the local maps' step time
  // where the map keeps the shapes (igea's and bunny's balls), 1.14x where it does not
  // (fertility's); the cached local maps are built for only 7-21 % of a region's relaxations.
  bool use_region_map(double max_anisotropy = std::numeric_limits<double>::infinity());
  bool uses_region_map() const;  // a map of the region is installed

 private:
  struct Private {};
  // The common part of both public constructors: D, a compact copy of M, validated parameters.
  Remesher(Domain domain, Mesh m, RemeshParams params, Private);
  void register_clients();
  void reserve_for_region();  // room in M's arrays for the region's growth
  void init_identity_coverage();
  void init_coverage_from_link();
  // Measures C(Delta) of M face f: in the fixed map when it holds the corners, otherwise in a
  // local parameterization around them.
  void measure_face_coverage(FaceHandle f);
  Coverage face_coverage(FaceHandle f) const;  // the same measurement, not stored
  // Measures the faces whose C(Delta) collapses and flips merged (CoverageStore::take_merged).
  void measure_merged_coverage();
  // The M vertices whose link point lies on a flagged D face, and focus_rings_ rings around them.
  std::vector<char> vertices_over(const std::vector<char>& d_faces) const;
  // `front` and focus_rings_ rings around it, marked per vertex id.
  std::vector<char> with_focus_rings(std::vector<VertexHandle> front) const;
  std::vector<char> active_vertices() const;
  // The moved D faces strained beyond focus_strain since they were last focused; they become the
  // reference of their next strain.
  std::vector<int> strained_faces(const std::vector<int>& moved);
  // Adds the link faces of the corners of M faces around `relifted` that face against D.
  void add_folded_faces(const std::vector<VertexHandle>& relifted, std::vector<int>& focus) const;
  // The active set's probe after a probe step's DCM passes (active_set.h): asks the vertices
  // where relaxing would take them, seeds those it takes beyond tau L, and sets ctx.active to
  // the seeds' rings (Restricted) or to all of M when nothing was seeded (Full).
  ActiveSet::Step probe(RemeshContext& ctx, std::vector<char>& active);
  // One vertex's answer to the probe: where relaxing would take it (nullopt: not asked after all).
  std::optional<Vec3> probe_answer(const RemeshContext& ctx, VertexHandle v,
                                   ParamCacheStats& stats) const;
  // DCM's split, collapse and flip passes (thesis 3.2) over ctx's vertices.
  void dcm_passes(RemeshContext& ctx);
  // The rings around the vertices changed since the last whole DCM pass that a probe's passes
  // visit (active_set.h: two hold both ends of every edge whose tests read a change, the third
  // keeps active what an operation there relaxes and flip-tests).
  static constexpr int kDcmChangeRings = 3;
  // The step's relaxation sweep over the pass's vertices: in vertex order; with
  // RemeshParams::relax_in_classes in classes of vertices three edges apart, each class planned
  // on several threads and made in vertex order (relaxation_classes.h); with relax_parts the
  // slabs' insides at the same time, then the band between them (relaxation_parts.h). Both get
  // the sweep's live, active vertices in order.
  void relax_sweep(RemeshContext& ctx);
  void relax_in_classes(RemeshContext& ctx, const std::vector<VertexHandle>& todo);
  void relax_in_parts(RemeshContext& ctx, const std::vector<VertexHandle>& todo);
  // The relaxation weight of a D vertex as a neighbour while M = D (region_param.h).
  double weight_at_identity(int d_vertex) const;

  Domain domain_;
  Mesh mesh_;
  RemeshParams params_;
  LinkProperty link_;
  Hub hub_;
  Dynamic dynamic_;
  LinkUpkeep link_upkeep_;
  std::unique_ptr<DomainSkeleton> domain_skeleton_;
  std::unique_ptr<Skeleton> skeleton_;
  std::unique_ptr<RegionGuard> region_;   // always there; vetoes nothing when empty
  bool region_map_wanted_ = false;        // use_region_map was called: set_region builds again
  double region_map_max_anisotropy_ = 0;  // use_region_map's bound, for set_region
  std::unique_ptr<ValenceStore> valence_;
  std::unique_ptr<CoverageStore> coverage_;
  std::unique_ptr<LocalParamCache> cache_;
  std::unique_ptr<DomainNearest> nearest_;  // D's AABB tree, built when first asked
  ChangeRecorder recorder_;
  ElementCounts counts_;                   // live vertices and faces (num_vertices, num_faces)
  FocusMembers focus_members_;             // the vertices over focus_faces_
  std::unique_ptr<ActiveSet> active_set_;  // null unless params_.active_set.enabled
  int iteration_ = 0;
  // Per M vertex id, the split that made it (RemeshContext::split_origins).
  std::vector<RemeshContext::SplitOrigin> split_origins_;
  std::size_t split_origins_base_ = 0;  // M0's vertex count (RemeshContext::split_origins_base)
  // The splits collapses undid in incremental steps (RemeshContext::undone_splits).
  std::deque<std::array<Vec3, 2>> undone_splits_;
  bool converged_ = false;
  bool focused_ = false;
  int focus_rings_ = 2;
  std::vector<char> focus_faces_;  // per D face
  // Per D face, its squared edge lengths when it was last focused (or at the first move): the
  // reference of the strain that puts it in focus again (empty until D first moves).
  std::vector<std::array<double, 3>> focus_reference_;
  // The faces the last move of D moved, and DomainChange::moved_set (renewed when they differ).
  std::vector<int> last_moved_faces_;
  std::uint64_t moved_set_ = 0;
};

// A compact copy of any mesh (live elements only, renumbered in order, points only).
Mesh compact_copy(const Mesh& m);

}  // namespace dynremesh
