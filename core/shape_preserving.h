#pragma once
// Floater's shape-preserving parameterization (Floater 1997, thesis ref. [21]) of a disk-like
// triangle patch: every interior vertex becomes the convex combination of its neighbours with the
// weights of the geodesic polar map of its 1-ring, and the boundary is held fixed.
#include <Eigen/Sparse>
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/profile_lu.h"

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

// Floater's system I - W of one patch, assembled and factored once and solved for any placement
// of the boundary: the weights W depend on the 3D positions alone, the boundary enters only the
// right-hand side. A local map whose projected boundary folds is retried with the boundary on a
// circle in the same system (local_param.cpp), without assembling and factoring it again.
class FloaterSystem {
 public:
  // As shape_preserving_parameterization, without the solve; ids and cache may both be null.
  // Returns false when an interior fan does not close or the system cannot be factored.
  bool build(const std::vector<Vec3>& positions, const std::vector<std::array<int, 3>>& faces,
             const std::vector<char>& boundary, const std::vector<int>* ids,
             FloaterWeightCache* cache);
  // Fills uv of the interior vertices from uv of the boundary ones (after a successful build).
  // Returns false when the solution is not finite.
  bool solve(std::vector<Vec2>& uv) const;

 private:
  struct Term {  // weight x uv[vertex] enters the right-hand side of `row`
    int row, vertex;
    double weight;
  };
  int m_ = 0;
  std::vector<int> unknown_;  // per patch vertex: its row, or -1 on the boundary
  std::vector<Term> terms_;
  bool pivoting_ = false;  // the profile LU refused: the pivoting LU holds the factors
  ProfileLu profile_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu_;
};

// Floater's weights of one interior vertex: p is its position, ring its neighbours in
// counter-clockwise order. Returns one weight per neighbour (non-negative, summing to 1).
std::vector<double> shape_preserving_weights(const Vec3& p, const std::vector<Vec3>& ring);

}  // namespace dynremesh
