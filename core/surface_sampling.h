#pragma once
// Deterministic area sampling of a triangle mesh and Metro-style one-sided distances
// (Cignoni, Rocchini, Scopigno: "Metro: measuring error on simplified surfaces", 1998).
#include <cstdint>
#include <vector>

#include "core/aabb_tree.h"
#include "core/mesh.h"

namespace dynremesh {

// `n_samples` points on the non-deleted faces of `mesh`, spread in proportion to face area:
// face i gets floor(N * A_0..i / A) - floor(N * A_0..i-1 / A) points (error diffusion, so the
// total is exactly N and no face's share is off by one or more), placed uniformly inside the
// face from a fixed-seed generator. The same mesh, count and seed give the same points on every
// platform (the generator and the float conversion are spelled out, not std:: distributions).
std::vector<Vec3> sample_surface(const Mesh& mesh, std::size_t n_samples, std::uint64_t seed);

// Distances from a set of points to a surface.
struct OneSidedDistance {
  double max = 0.0;
  double mean = 0.0;
  double rms = 0.0;
  std::size_t samples = 0;
};

// Distances from `points` to the surface indexed by `target`. The queries run on the machine's
// threads, the summation in point order, so the result is deterministic and the same for any
// thread count.
OneSidedDistance one_sided_distance(const std::vector<Vec3>& points, const AabbTree& target);

}  // namespace dynremesh
