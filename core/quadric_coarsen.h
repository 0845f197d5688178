#pragma once
// Coarsening by half-edge collapses in Garland–Heckbert quadric-error order (beyond thesis 4.2,
// which coarsens by DCM at a coarse band): a priority queue of half-edges from -> to keyed by the
// error of the sum of both endpoints' quadrics at `to`, the quadrics taken from M's face planes
// when the queue starts (D's: simplify starts with M = D) and, along the boundary and the
// skeleton, from planes through the bone edges perpendicular to their faces. A half-edge collapse
// keeps `to` where it is, so every vertex stays exactly on D at its link point; both directions of
// every edge are in the queue, so each collapse takes the better one.
//
// Each collapse goes through Dynamic (all Hub clients follow; the skeleton and region vetoes
// apply) and must pass DCM's collapse test without its length limit (2-manifold, D's boundary
// kept, the skeleton's rules, no triangle facing against D under its corners), no surviving
// triangle turning by more than max_normal_turn, and no new triangle with a smaller angle than
// min_angle (or than the smallest angle around `from` before, when that is smaller). A refused
// candidate is looked at again when its neighbourhood changes.
//
// Polishing (`polish_angles`): angle-raising flips of nearly planar pairs, for the triangle
// quality the greedy collapses do not care about; optionally (off by default: at 2 % it raised
// bunny's Hausdorff distance from 1.28x to 2.21x the quadric decimater's for 3.6 degrees more
// minimum angle) relaxation sweeps of the vertices of small-angle triangles in ring maps.
#include <cstddef>

namespace dynremesh {

class Remesher;

struct QuadricCoarsenOptions {
  std::size_t faces = 0;          // stop at this many faces (or fewer: a collapse removes 2)
  double max_normal_turn = 60.0;  // degrees, per surviving triangle
  // Degrees. When no candidate passes before the count, the queue goes on with half the guard,
  // and so on (below 1 degree: none).
  double min_angle = 10.0;
  double boundary_weight = 1.0;  // of the bone/boundary constraint planes, per unit length^2
};

struct QuadricCoarsenReport {
  std::size_t collapses = 0;
  struct Refusals {  // popped candidates that failed a test, by test
    std::size_t dcm = 0, normal_turn = 0, angle = 0, vetoed = 0;
  } refusals;
  std::size_t faces = 0;
  bool reached = false;  // faces <= options.faces
};

// Collapses on r's M (started with M = D, its link and skeleton) until options.faces.
QuadricCoarsenReport quadric_coarsen(Remesher& r, const QuadricCoarsenOptions& options);

struct PolishOptions {
  double flip_max_dihedral = 10.0;  // degrees: flip only pairs this close to planar (both ways)
  double relax_below = 0.0;         // degrees: relax the vertices of triangles under it (0: off)
  int relax_sweeps = 0;
  int threads = 1;  // for measuring C(Delta) of every face (the same result for any count)
};

struct PolishReport {
  std::size_t flips = 0;
  std::size_t relaxed = 0;  // vertex moves
};

// Raises M's angles after quadric_coarsen (measures C(Delta) of every face first).
PolishReport polish_angles(Remesher& r, const PolishOptions& options);

}  // namespace dynremesh
