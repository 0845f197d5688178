#include "core/domain.h"

#include <limits>

#include "core/geometry.h"

namespace dynremesh {

Domain::Domain(Mesh mesh) : mesh_(std::move(mesh)) {
  // Handles must be dense: a domain is built from a compact mesh.
  if (mesh_.has_face_status()) mesh_.garbage_collection();
  const int nf = static_cast<int>(mesh_.n_faces());
  corners_.resize(nf);
  neighbors_.resize(nf);
  normals_.resize(nf);
  areas_.resize(nf);
  for (auto f : mesh_.faces()) {
    int k = 0;
    for (auto h : f.halfedges()) {
      corners_[f.idx()][k] = h.from().idx();
      auto opposite = h.opp().face();
      neighbors_[f.idx()][k] = opposite.is_valid() ? opposite.idx() : -1;
      ++k;
    }
    const auto& c = corners_[f.idx()];
    const Vec3 n = triangle_normal_unnormalized(point(c[0]), point(c[1]), point(c[2]));
    const double len = n.norm();
    areas_[f.idx()] = 0.5 * len;
    normals_[f.idx()] = len > 0 ? Vec3(n / len) : Vec3(0, 0, 0);
  }
  vertex_faces_.resize(mesh_.n_vertices());
  for (auto v : mesh_.vertices())
    for (auto f : v.faces()) vertex_faces_[v.idx()].push_back(f.idx());

  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (auto v : mesh_.vertices()) {
    lo.minimize(mesh_.point(v));
    hi.maximize(mesh_.point(v));
  }
  diagonal_ = mesh_.n_vertices() ? (hi - lo).norm() : 0.0;
  mean_edge_ = dynremesh::mean_edge_length(mesh_);
}

Vec3 Domain::centroid(int f) const {
  const auto& c = corners_[f];
  return (point(c[0]) + point(c[1]) + point(c[2])) / 3.0;
}

}  // namespace dynremesh
