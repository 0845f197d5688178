#pragma once
// Mesh simplification with the remesher (thesis 4.2): a coarse band on DCM with the skeleton
// kept. The particle system spreads the remaining vertices evenly over D, and the collapses are
// steered by edge length instead of a priority queue. A face count is reached by choosing the
// target edge from the area (an equilateral triangle of edge L has area sqrt(3)/4 L^2, so
// N faces cover A when L = sqrt(4 A / (sqrt(3) N))) and correcting L between rounds by
// sqrt(F / N), F the face count the last round settled at (faces scale with 1 / L^2).
//
// Coarsening is progressive: one step at each of L0 g, L0 g^2, ... (L0 the mean edge of D) before
// the rounds at the final L, so every step's collapses and local maps span a few rings of the
// previous resolution instead of the final coarse one; the last step's faces per equilateral
// triangle correct the first round's L. Collapses are relaxed by the step's sweep, not one by one
// (their merged coverage is measured again before the sweep, see CoverageStore::take_merged).
#include <functional>
#include <optional>
#include <string>

#include "core/domain_skeleton.h"
#include "core/mesh.h"
#include "core/quadric_coarsen.h"

namespace dynremesh {

// How the coarse mesh is made. Quadric: half-edge collapses in quadric-error order straight to
// the count, then angle polishing (quadric_coarsen.h). CoarseEps: the thesis' path, the remesher
// at a coarse band (progressive coarsening and rounds, below).
enum class SimplifyOrder { Quadric, CoarseEps };

// Parses "quadric" or "coarse-eps"; throws InputError naming the value otherwise.
SimplifyOrder parse_simplify_order(const std::string& name);

struct SimplifyOptions {
  SimplifyOrder order = SimplifyOrder::Quadric;  // measured: see docs/engine.md
  // Exactly one of the two: a face count (reached within `tolerance`) or a target edge length.
  std::optional<std::size_t> faces;
  std::optional<double> target_edge;
  double tolerance = 0.05;    // relative, on the face count
  SkeletonSpec skeleton;      // features to keep (D's boundary always)
  int max_rounds = 8;         // corrections of L
  int round_iterations = 12;  // at most, per round; a round ends early once the count settles
  // Progressive coarsening ("as coarse as the parameterizations allow", thesis 4.2): before the
  // rounds at the final L, one step each at targets growing from D's mean edge by this factor,
  // so that each step's local maps hold a few rings of the previous resolution. <= 1: start at
  // the final L at once.
  double coarsening_factor = 2.0;
  // Relax each collapse's kept vertex at once (RemeshParams::relax_after_collapse) during the
  // coarsening steps and the rounds; off, the step's sweep relaxes it.
  bool relax_after_collapse = false;
  // The quadric order's collapse tests and its polishing (a target edge is turned into the
  // count of equilateral triangles of that edge on D's area).
  QuadricCoarsenOptions quadric;
  PolishOptions polish;
  // round -1: the coarsening steps (iteration counts them).
  std::function<void(int round, int iteration, std::size_t faces, double target)> progress;
};

struct SimplifyResult {
  Mesh mesh;
  std::size_t faces = 0;
  double target_edge = 0;  // the L of the last round
  int rounds = 0, iterations = 0;
  int coarsening_steps = 0;  // of the progressive coarsening, before the rounds
  bool reached = true;       // the face count is within the tolerance (always true for target_edge)
};

// Area of all faces of m.
double surface_area(const Mesh& m);
// The target edge length for n faces on a surface of area a.
double edge_for_faces(double area, std::size_t n);

// The target edge a simplification of d starts from: options.target_edge, or the equilateral
// edge of the face count on d's area. Also the shortest feature worth keeping at that scale
// (FeatureOptions::min_length). Throws InputError for bad options.
double simplify_target_edge(const Mesh& d, const SimplifyOptions& options);

// Throws InputError for bad options (neither or both targets, zero faces, non-positive length).
SimplifyResult simplify(const Mesh& d, const SimplifyOptions& options);

class Remesher;
// Simplifies in place: coarsens the remesher `r` (started with M = D; its skeleton is the one
// kept, options.skeleton is not read) and leaves it at the coarse M with its link, so that a
// caller can go on from there (semi-regular refinement, thesis 4.3). The result's mesh is M.
SimplifyResult simplify(Remesher& r, const SimplifyOptions& options);

}  // namespace dynremesh
