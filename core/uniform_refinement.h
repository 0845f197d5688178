#pragma once
// Uniform topological refinement of a running remesh M (thesis 4.3), built from the Dynamic
// operators of 3.2 so that every Hub client (link, skeleton, coverage, caches, recorders) follows:
//   - dyadic: every edge split once, then in every old face the one edge from the first split
//     vertex to the opposite old corner flipped: the 1-to-4 split as three splits and a flip
//     (thesis Fig. 2.3). Bone edges are split (two bone halves), never flipped.
//   - sqrt3: every face 1-to-3 split, then every old edge flipped (Kobbelt's sqrt3 step). A bone
//     or boundary edge may not flip, so this step exists only for M without bones.
//   - triadic: two sqrt3 steps at once (thesis 4.3, for M with a skeleton): every face 1-to-3
//     split, every old edge split twice (trisected), then each centre-to-old-corner edge flipped,
//     which gives the regular 1-to-9 split; old edges map to three collinear edges, so bones stay
//     bones.
// A new vertex starts at a parent (as every split does) and is placed at once at its subdivision
// point on D through the link: the midpoint (or third) of its edge in its local map, along D's
// bone polyline for a bone vertex, the centroid of the face for a sqrt3 centre. Connectivity is
// never changed beyond the scheme (no DCM), so the result is exactly the uniform refinement.
#include <array>
#include <memory>
#include <span>
#include <vector>

#include "core/remesher.h"

namespace dynremesh {

enum class RefinementKind { Dyadic, Sqrt3, Triadic };

// What one refinement did: the parents of every vertex it added (M handle indices), in the order
// they were added. Edge vertices: {a, b, -1}, the vertex lying at fraction t of a -> b (1/2 for
// dyadic, 1/3 for the first and, as {b, a}, the second point of a trisected edge); face centres:
// the face's three corners in its orientation.
struct Refinement {
  std::vector<VertexHandle> added;
  std::vector<std::array<int, 3>> parents;
  // The ring map each added vertex was placed in (nullptr: none could be built), in the order of
  // `added`, and whether it was a split corner's kept map (refine_uniformly) rather than built
  // for the vertex. It spans the old faces around the split element, which hold the vertex's
  // final ring, so the relaxation after the level can start from it.
  std::vector<LocalParamPtr> maps;
  std::vector<char> borrowed;
  std::size_t flips = 0;
  // New vertices no checked move could put at their subdivision point (the kernel or fold test
  // refused it, halved too): they took the point unchecked (a degenerate triangle would be
  // worse) or a point short of it, and are left to the relaxation.
  std::size_t unplaced = 0;
  // Flips Dynamic refused (a topological impossibility or a client's veto): the result is then
  // not the uniform refinement. Always 0 on a valid manifold M without bone flips required.
  std::size_t refused = 0;
};

// One refinement step of every face of r's M. Throws InputError for Sqrt3 on an M with bone edges.
// The placements of the new vertices are worked out on up to `threads` threads; the result is
// the same for any count. The last-resort projection asks r's own tree of D
// (Remesher::closest_on_domain), kept from one call to the next. `kept_maps`
// (optional, indexed by M vertex) are ring maps of the old vertices: a new vertex is placed in
// the first of its split corners' maps that holds its ring (the thesis' cache: a split vertex
// inherits its parent's map), and a ring map is built only when none does.
Refinement refine_uniformly(Remesher& r, RefinementKind kind, int threads = 1,
                            std::span<const LocalParamPtr> kept_maps = {});

// True when v's and every neighbour's link point lie in `map`'s domain (it can relax v).
bool holds_ring(const Remesher& r, const LocalParam& map, VertexHandle v);

// A local map of D around v's 1-ring: a disk grown from v's place towards the ring's centre until
// it holds v's and every neighbour's link point. Unlike the relaxation's cached map it need not
// hold C(Delta) of the ring, which on a coarse M covers so much of D that the domain is often no
// disk. nullptr when none could be built.
LocalParamPtr ring_map(const Remesher& r, VertexHandle v);

// The factor by which the face count grows.
int face_factor(RefinementKind kind);

}  // namespace dynremesh
