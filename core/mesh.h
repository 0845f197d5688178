#pragma once
// The mesh type every module shares: an OpenMesh triangle mesh with double-precision points.
// Status attributes are on so that operators can delete elements lazily (garbage collection is
// an explicit, rare step, because it renumbers handles).
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace dynremesh {

struct MeshTraits : public OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};

using Mesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using Vec3 = OpenMesh::Vec3d;
using VertexHandle = OpenMesh::VertexHandle;
using FaceHandle = OpenMesh::FaceHandle;
using EdgeHandle = OpenMesh::EdgeHandle;
using HalfedgeHandle = OpenMesh::HalfedgeHandle;

// The mean length of m's (non-deleted) edges, 0 without edges.
inline double mean_edge_length(const Mesh& m) {
  double sum = 0;
  std::size_t n = 0;
  for (auto e : m.edges()) sum += m.calc_edge_length(e), ++n;
  return n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace dynremesh
