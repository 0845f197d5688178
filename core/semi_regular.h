#pragma once
// Semi-regular remeshing (thesis 4.3): a coarse base mesh S_0 by the remesher's simplification
// (4.2), then level by level the uniform topological refinement of every face
// (uniform_refinement.h), each level relaxed on D through the link with its connectivity fixed
// (no DCM: splits, collapses or flips would break the subdivision connectivity). The hierarchy
// S_0 ... S_K has subdivision connectivity and every vertex on D.
//
// The skeleton (thesis 4.3, last paragraph): a bone edge may not flip, and a sqrt3 step flips
// every old edge, so with bone edges (features, or D's boundary, which is always a bone) sqrt3
// steps are applied two at once, as the 1-to-9 split, where every old edge maps to three
// collinear edges and bones stay bones. The dyadic 1-to-4 split (three splits and a flip) flips
// only edges inside an old face, never an old edge, so it keeps the skeleton one step at a time.
#include <array>
#include <functional>
#include <utility>
#include <vector>

#include "core/domain_skeleton.h"
#include "core/link.h"
#include "core/mesh.h"
#include "core/simplify.h"

namespace dynremesh {

enum class SubdivisionScheme { Midpoint, Sqrt3 };

// Parses "midpoint" or "sqrt3"; throws InputError naming the value otherwise.
SubdivisionScheme parse_subdivision_scheme(const std::string& name);

struct SemiRegularOptions {
  std::size_t base_faces = 0;  // S_0's face count (reached within 5 %)
  // Refinement steps: 1-to-4 splits (midpoint) or sqrt3 steps; with bone edges and sqrt3 it must
  // be even (two steps at once).
  int levels = 0;
  SubdivisionScheme scheme = SubdivisionScheme::Midpoint;
  SkeletonSpec skeleton;                              // features to keep (D's boundary always)
  SimplifyOrder base_order = SimplifyOrder::Quadric;  // how S_0 is made (simplify.h)
  // Relaxation after each level: at most this many sweeps over all vertices, fewer once no
  // vertex moves farther than relax_tolerance times the level's mean edge length.
  int relax_sweeps = 3;
  double relax_tolerance = 0.01;
  // A vertex's ring map is reused at finer levels while it holds the ring and was built at most
  // this many levels before (0: every level builds its own maps). Older maps span many more
  // faces than a ring needs, and a larger flattened disk is more distorted.
  int map_reuse_levels = 1;
  // Threads that work out each vertex class's relaxation moves (relaxation_classes.h); 0: the
  // machine's hardware threads. The hierarchy is the same for any count.
  int threads = 0;
  // Refuse requests that would make more faces than this (memory and time).
  std::size_t max_faces = 20'000'000;
};

struct SemiRegularLevel {
  int step = 0;  // refinement steps applied since S_0 (sqrt3 with bones: 0, 2, 4, ...)
  Mesh mesh;     // compact; the vertices of the previous level keep their indices
  std::vector<LinkPoint> link;  // per vertex of `mesh`
  // Per vertex added by this level (indices from the previous level's vertex count on): its
  // parents as in Refinement::parents, in `mesh`'s indices.
  std::vector<std::array<int, 3>> parents;
  std::vector<std::pair<int, int>> bone_edges;  // M's skeleton, in `mesh`'s indices
  std::vector<int> corners;
  double seconds = 0;         // refinement and relaxation of this level (S_0: simplification)
  double refine_seconds = 0;  // the topological refinement and placement alone
  int relax_sweeps = 0;       // sweeps done
  double max_move = 0;        // longest move in the last sweep
  std::size_t unplaced = 0;   // new vertices not placed at their subdivision point
  std::size_t refused = 0;    // operations Dynamic refused (0 for an exact refinement)
};

struct SemiRegularResult {
  std::vector<SemiRegularLevel> levels;  // S_0 first
  bool two_steps_at_once = false;        // sqrt3 with bone edges: the 1-to-9 split
  bool base_reached = true;              // S_0 within 5 % of base_faces
  double base_target_edge = 0;
};

// The base mesh's target edge: that of base_faces equilateral triangles covering D. An automatic
// skeleton for the hierarchy is detected at this scale (FeatureOptions::min_length): the base
// cannot hold creases shorter or flatter than its edges, and on a scan the noise it would keep
// as corners and bones carries its slivers through every level.
double semi_regular_base_edge(const Mesh& d, std::size_t base_faces);

// Throws InputError for bad options (no base faces, negative levels, odd sqrt3 levels with a
// skeleton, too many faces). `on_level` (optional) sees each level as soon as it is done.
SemiRegularResult semi_regular(const Mesh& d, const SemiRegularOptions& options,
                               const std::function<void(const SemiRegularLevel&)>& on_level = {});

}  // namespace dynremesh
