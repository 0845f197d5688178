#include "core/domain.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <string>

#include "core/errors.h"
#include "core/geometry.h"

namespace dynremesh {

namespace {
std::uint64_t new_revision() {
  static std::atomic<std::uint64_t> last{0};
  return ++last;
}
}  // namespace

Domain::Domain(Mesh mesh) : mesh_(std::move(mesh)), revision_(new_revision()) {
  // Handles must be dense: a domain is built from a compact mesh.
  if (mesh_.has_face_status()) mesh_.garbage_collection();
  const int nf = static_cast<int>(mesh_.n_faces());
  corners_.resize(nf);
  neighbors_.resize(nf);
  normals_.resize(nf);
  areas_.resize(nf);
  centroids_.resize(nf);
  for (auto f : mesh_.faces()) {
    int k = 0;
    for (auto h : f.halfedges()) {
      corners_[f.idx()][k] = h.from().idx();
      auto opposite = h.opp().face();
      neighbors_[f.idx()][k] = opposite.is_valid() ? opposite.idx() : -1;
      ++k;
    }
    update_face(f.idx());
  }
  vertex_faces_.resize(mesh_.n_vertices());
  for (auto v : mesh_.vertices())
    for (auto f : v.faces()) vertex_faces_[v.idx()].push_back(f.idx());
  update_extent();
}

void Domain::update_face(int f) {
  const auto& c = corners_[f];
  const Vec3 n = triangle_normal_unnormalized(point(c[0]), point(c[1]), point(c[2]));
  const double len = n.norm();
  areas_[f] = 0.5 * len;
  normals_[f] = len > 0 ? Vec3(n / len) : Vec3(0, 0, 0);
  centroids_[f] = (point(c[0]) + point(c[1]) + point(c[2])) / 3.0;
}

std::array<double, 3> Domain::squared_edge_lengths(int f) const {
  const auto& c = corners_[f];
  std::array<double, 3> out;
  for (int k = 0; k < 3; ++k) out[k] = (point(c[(k + 1) % 3]) - point(c[k])).sqrnorm();
  return out;
}

double Domain::strain(int f, const std::array<double, 3>& reference) const {
  const std::array<double, 3> now = squared_edge_lengths(f);
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    if (!(reference[k] > 0)) {
      if (now[k] != reference[k]) return HUGE_VAL;
      continue;
    }
    worst = std::max(worst, std::abs(std::sqrt(now[k] / reference[k]) - 1.0));
  }
  return worst;
}

void Domain::update_extent() {
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (auto v : mesh_.vertices()) {
    lo.minimize(mesh_.point(v));
    hi.maximize(mesh_.point(v));
  }
  diagonal_ = mesh_.n_vertices() ? (hi - lo).norm() : 0.0;
  mean_edge_ = dynremesh::mean_edge_length(mesh_);
}

std::vector<int> Domain::move_vertices(std::span<const int> vertices,
                                       std::span<const Vec3> positions) {
  if (vertices.size() != positions.size())
    throw InputError("moving D: " + std::to_string(vertices.size()) + " vertices but " +
                     std::to_string(positions.size()) + " positions");
  const int nv = static_cast<int>(mesh_.n_vertices());
  std::vector<char> seen(nv, 0);
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const int v = vertices[i];
    if (v < 0 || v >= nv)
      throw InputError("moving D: vertex index " + std::to_string(v) + " (entry " +
                       std::to_string(i) + ") is out of range [0, " + std::to_string(nv) + ")");
    if (seen[v]) throw InputError("moving D: vertex " + std::to_string(v) + " is listed twice");
    seen[v] = 1;
    const Vec3& p = positions[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      throw InputError("moving D: the new position of vertex " + std::to_string(v) +
                       " is not finite");
  }
  std::vector<int> changed;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const VertexHandle v(vertices[i]);
    if (mesh_.point(v) == positions[i]) continue;
    mesh_.set_point(v, positions[i]);
    const auto& faces = vertex_faces_[v.idx()];
    changed.insert(changed.end(), faces.begin(), faces.end());
  }
  if (changed.empty()) return changed;
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  for (int f : changed) update_face(f);
  update_extent();
  revision_ = new_revision();
  return changed;
}

}  // namespace dynremesh
