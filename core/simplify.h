#pragma once
// Mesh simplification with the remesher (thesis 4.2): a coarse band on DCM with the skeleton
// kept. The particle system spreads the remaining vertices evenly over D, and the collapses are
// steered by edge length instead of a priority queue. A face count is reached by choosing the
// target edge from the area (an equilateral triangle of edge L has area sqrt(3)/4 L^2, so
// N faces cover A when L = sqrt(4 A / (sqrt(3) N))) and correcting L between rounds by
// sqrt(F / N), F the face count the last round settled at (faces scale with 1 / L^2).
#include <functional>
#include <optional>

#include "core/domain_skeleton.h"
#include "core/mesh.h"

namespace dynremesh {

struct SimplifyOptions {
  // Exactly one of the two: a face count (reached within `tolerance`) or a target edge length.
  std::optional<std::size_t> faces;
  std::optional<double> target_edge;
  double tolerance = 0.05;    // relative, on the face count
  SkeletonSpec skeleton;      // features to keep (D's boundary always)
  int max_rounds = 8;         // corrections of L
  int round_iterations = 12;  // at most, per round; a round ends early once the count settles
  std::function<void(int round, int iteration, std::size_t faces, double target)> progress;
};

struct SimplifyResult {
  Mesh mesh;
  std::size_t faces = 0;
  double target_edge = 0;  // the L of the last round
  int rounds = 0, iterations = 0;
  bool reached = true;  // the face count is within the tolerance (always true for target_edge)
};

// Area of all faces of m.
double surface_area(const Mesh& m);
// The target edge length for n faces on a surface of area a.
double edge_for_faces(double area, std::size_t n);

// Throws InputError for bad options (neither or both targets, zero faces, non-positive length).
SimplifyResult simplify(const Mesh& d, const SimplifyOptions& options);

class Remesher;
// Simplifies in place: coarsens the remesher `r` (started with M = D; its skeleton is the one
// kept, options.skeleton is not read) and leaves it at the coarse M with its link, so that a
// caller can go on from there (semi-regular refinement, thesis 4.3). The result's mesh is M.
SimplifyResult simplify(Remesher& r, const SimplifyOptions& options);

}  // namespace dynremesh
