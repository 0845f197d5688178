#pragma once
// Parameters of the dynamic remesher (thesis 3.1-3.2).
#include <functional>
#include <memory>
#include <optional>

#include "core/active_set.h"
#include "core/domain_skeleton.h"
#include "core/link.h"
#include "core/local_param.h"
#include "core/region.h"

namespace dynremesh {

class SizingField;

// The edge-length band of DCM: edges shorter than eps_min collapse, longer than eps_max split.
// Given explicitly, eps_max > 2 eps_min is required, or a split would make two edges that are
// too short (thesis 3.2). Given as a target length L, the band is (4/5 L, 4/3 L), the choice of
// Botsch & Kobbelt that the peers use: there the collapse test "no new edge longer than eps_max"
// keeps the split halves from collapsing back.
struct EdgeTargets {
  double eps_min = 0, eps_max = 0;
  bool from_target_length = false;

  static EdgeTargets from_length(double target);
  static EdgeTargets from_band(double eps_min, double eps_max);
  // The edge length the band aims at.
  double target() const;
  // Throws InputError naming the violated condition.
  void validate() const;
};

// Weights of the umbrella operator. CoveredArea is the thesis' choice (weights proportional to
// the area of D covered by each neighbour's 1-ring); AreaRatio (default) is that area over the
// neighbour's 1-ring area in M, which keeps the thesis' pull towards surface M would miss but is
// uniform where M already covers D faithfully, giving better-shaped triangles; Uniform is
// omega = 1.
enum class RelaxationWeights { AreaRatio, CoveredArea, Uniform };

struct RemeshParams {
  EdgeTargets targets;
  double lambda = 1.0;  // umbrella step p <- p + lambda U(p), 0 < lambda <= 1
  RelaxationWeights weights = RelaxationWeights::AreaRatio;
  int max_step_halvings = 5;  // fold veto: halve a move up to this often, then keep the vertex
  LocalParamOptions local_param;
  // Triangles with a smaller angle (degrees) are mended after each sweep; 0 turns it off.
  double sliver_angle = 30.0;
  // Relax the kept vertex of every collapse at once (thesis 3.2). Off: collapses only flip-test
  // around it and the step's sweep relaxes it; when coarsening far from D's resolution each such
  // relaxation needs a local map of the ring's growing coverage, the main cost of simplification.
  bool relax_after_collapse = true;
  // Split the triangles that cannot follow D (a rim or sheet thinner than L bridged by one
  // triangle; fold_split.h) after the relaxation sweep, and refuse collapses that would bring
  // them back. Simplification turns it off: a coarse mesh cannot follow parts thinner than its
  // edge, and must reach its face count.
  bool follow_thin_parts = true;
  // The chord tolerance on creases (crease_chord.h) as a fraction of L; <= 0 turns it off
  // (simplification does: a coarse mesh spends its faces on the surface, not on round creases).
  double crease_chord_tolerance = 0.03;
  // Converged when a step changes no connectivity and no vertex moves farther than this fraction
  // of the target edge length.
  double convergence_tolerance = 2e-3;
  // Sizing hook (thesis abstract: a user-defined scalar field): multiplies each neighbour's
  // relaxation weight. Unset: 1 everywhere.
  std::function<double(const LinkPoint&)> density;
  // Sizing field (sizing_field.h): a target edge length per D vertex. Scales DCM's band locally
  // by L(x) / targets.target() and the umbrella weights by the inverse square of that. Unset:
  // uniform (the band as given).
  std::shared_ptr<const SizingField> sizing;
  // Feature edges and corners of D to preserve (thesis 3.3.3); D's boundary is always added.
  SkeletonSpec skeleton;
  // Region-restricted remeshing (thesis 4.1, region.h): only inside the region; empty: all of D.
  RegionSpec region;
  // Active-set iterations (active_set.h): steps work only where something moved or changed.
  // Off by default, so a batch remesh is the thesis' iteration, bit for bit.
  ActiveSetParams active_set;
  // A restricted step (active set or focus) walks every element and tests is_active instead of
  // visiting only those around the active vertices (active_elements.h). The same result bit for
  // bit, only slower: the reference the tests hold the restricted walk to.
  bool walk_all_elements = false;
  // The relaxation sweep of a step in vertex classes (relaxation_classes.h: any two vertices of
  // a class at least three edges apart), each class's moves worked out on `threads` threads and
  // then made in vertex order: Gauss-Seidel in class order instead of vertex order. The result
  // depends on the classes (M's connectivity and the step's active vertices), never on the
  // thread count. Off by default and in the service's sessions: class order cost about a
  // quarter more on one thread, and a second core did not win it back (docs/engine.md).
  bool relax_in_classes = false;
  // The relaxation sweep of a step in this many parts of M (relaxation_parts.h: slabs whose
  // insides are relaxed at the same time, each in vertex order, then the band between them);
  // 0 or 1: one sweep in vertex order. Sweeps over fewer than kMinPartsSweep vertices stay in
  // vertex order. The result depends on the part count, never on the thread count. Ignored with
  // relax_in_classes.
  int relax_parts = 0;
  static constexpr std::size_t kMinPartsSweep = 2048;
  // Threads for the class or part sweep and for the active set's probe (0: the machine's
  // hardware threads). Leaves no trace in the result.
  int threads = 1;
  // Modeling (Remesher::move_domain, thesis 4.4.5): a moved D face joins the focus of the steps
  // only once its strain (Domain::strain) since it was last focused exceeds this; below it M
  // just follows D through its link. A rigid motion strains nothing, so M moves with it and the
  // steps have nothing to do; negative: every moved face is focused. Unset (the default): the
  // maps' own tolerance, local_param.keep_strain (5 % unless set), on purpose: a vertex whose map
  // is kept relaxes in the 2D picture the map had before D moved (the same map positions, the same
  // link points), so its move answers the strain only through the umbrella's weights, and the
  // default AreaRatio weights divide D's covered area by M's, which stretch together. Below the
  // maps' tolerance relaxing a strained vertex thus only goes on with what earlier changes left to
  // relax (which the active set's tau rule and the later steps do anyway); at it, its map is
  // rebuilt on the moved D and its relaxation sees the new shape. Benchmark (igea drag, 20k-vertex
  // region, converged start, alternating runs): 2 % -> 5 % relaxed half as many vertices (cache
  // hits 67k -> 21k in 20 updates, misses the same 27k), 1.4-1.5x the updates per second; the
  // region's minimum angle during the drag 26.6 -> 23.6 deg, after it 31.3 -> 28.3 deg.
  std::optional<double> focus_strain;
  // The focus tolerance in force: focus_strain, or the maps' keep_strain when it is unset.
  double focus_tolerance() const { return focus_strain.value_or(local_param.keep_strain); }
};

}  // namespace dynremesh
