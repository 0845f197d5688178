#pragma once
// Floater's shape-preserving parameterization (Floater 1997, thesis ref. [21]) of a disk-like
// triangle patch: every interior vertex becomes the convex combination of its neighbours with the
// weights of the geodesic polar map of its 1-ring, and the boundary is held fixed.
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace dynremesh {

// positions: 3D points of the patch vertices; faces: counter-clockwise corner triples; boundary:
// 1 for boundary vertices, whose uv must already be set. Fills uv of the interior vertices.
// Returns false when the linear system cannot be solved.
bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv);

// Floater's weights of the vertices of one mesh, kept from patch to patch: an interior vertex of
// a patch has its whole fan in it, so its weights depend on the mesh alone, and the local maps of
// a semi-regular level share most of their vertices with their neighbours' maps. An entry is
// used only for the same ring (the same neighbours in the same order), so the weights are the
// ones a fresh computation gives, bit for bit.
class FloaterWeightCache {
 public:
  // Forgets every entry when `revision` (Domain::revision) differs from the bound one.
  void bind(std::uint64_t revision);
  // The weights of vertex `id` at p with the ring `ring_ids` at `ring` (d neighbours).
  const double* weights(int id, const Vec3& p, const int* ring_ids, const Vec3* ring, int d);

 private:
  struct Entry {
    std::vector<int> ring;
    std::vector<double> weights;
  };
  std::uint64_t revision_ = 0;
  std::vector<Entry> entries_;
};

// The same with each patch vertex's id in the mesh (parallel to positions) and a cache of the
// weights by id.
bool shape_preserving_parameterization(const std::vector<Vec3>& positions,
                                       const std::vector<std::array<int, 3>>& faces,
                                       const std::vector<char>& boundary, std::vector<Vec2>& uv,
                                       const std::vector<int>& ids, FloaterWeightCache& cache);

// Floater's weights of one interior vertex: p is its position, ring its neighbours in
// counter-clockwise order. Returns one weight per neighbour (non-negative, summing to 1).
std::vector<double> shape_preserving_weights(const Vec3& p, const std::vector<Vec3>& ring);

}  // namespace dynremesh
