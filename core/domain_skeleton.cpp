#include "core/domain_skeleton.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

namespace {
constexpr double kZero = 1e-12;  // barycentrics below this count as zero (on an edge or vertex)

HalfedgeHandle find_domain_halfedge(const Mesh& m, int a, int b) {
  const int n = static_cast<int>(m.n_vertices());
  if (a < 0 || b < 0 || a >= n || b >= n) return HalfedgeHandle();
  return m.find_halfedge(VertexHandle(a), VertexHandle(b));
}
}  // namespace

DomainSkeleton::DomainSkeleton(const Domain& d, const SkeletonSpec& spec)
    : d_(&d),
      bone_(d.mesh().n_edges(), 0),
      user_corner_(d.mesh().n_vertices(), 0),
      out_(d.mesh().n_vertices()) {
  const Mesh& m = d.mesh();
  for (auto e : m.edges())
    if (m.is_boundary(e)) set_bone(e, true);
  for (std::size_t i = 0; i < spec.bone_edges.size(); ++i) {
    const auto [a, b] = spec.bone_edges[i];
    const HalfedgeHandle h = find_domain_halfedge(m, a, b);
    if (!h.is_valid()) {
      std::ostringstream msg;
      msg << "skeleton bone edge " << i << " (" << a << ", " << b << ") is not an edge of the mesh";
      throw InputError(msg.str());
    }
    set_bone(m.edge_handle(h), true);
  }
  for (std::size_t i = 0; i < spec.corners.size(); ++i) {
    const int v = spec.corners[i];
    if (v < 0 || v >= static_cast<int>(m.n_vertices())) {
      std::ostringstream msg;
      msg << "skeleton corner " << i << " (vertex " << v << ") is out of range (the mesh has "
          << m.n_vertices() << " vertices)";
      throw InputError(msg.str());
    }
    user_corner_[v] = 1;
  }
}

bool DomainSkeleton::is_corner(int v) const {
  if (user_corner_[v]) return true;
  if (out_[v].empty()) return false;
  return out_[v].size() != 2 || sharp_bend(v);
}

bool DomainSkeleton::sharp_bend(int v) const {
  const Mesh& m = d_->mesh();
  const Vec3& p = m.point(VertexHandle(v));
  const Vec3 a = m.point(m.to_vertex_handle(out_[v][0])) - p;
  const Vec3 b = m.point(m.to_vertex_handle(out_[v][1])) - p;
  const double len = a.norm() * b.norm();
  if (!(len > 0)) return true;
  return OpenMesh::dot(a, b) / len > std::cos(kCornerBendDegrees * M_PI / 180.0);
}

void DomainSkeleton::set_bone(EdgeHandle e, bool bone) {
  if (bool(bone_[e.idx()]) == bone) return;
  bone_[e.idx()] = bone;
  const Mesh& m = d_->mesh();
  for (int k = 0; k < 2; ++k) {
    const HalfedgeHandle h = m.halfedge_handle(e, k);
    auto& out = out_[m.from_vertex_handle(h).idx()];
    if (bone)
      out.push_back(h);
    else
      out.erase(std::remove(out.begin(), out.end(), h), out.end());
  }
  num_bones_ += bone ? 1 : -1;
}

void DomainSkeleton::set_user_corner(int v, bool corner) { user_corner_[v] = corner; }

SkeletonSpec DomainSkeleton::spec() const {
  SkeletonSpec s;
  const Mesh& m = d_->mesh();
  for (auto e : m.edges()) {
    if (!bone_[e.idx()]) continue;
    const auto h = m.halfedge_handle(e, 0);
    s.bone_edges.emplace_back(m.from_vertex_handle(h).idx(), m.to_vertex_handle(h).idx());
  }
  for (std::size_t v = 0; v < user_corner_.size(); ++v)
    if (user_corner_[v]) s.corners.push_back(static_cast<int>(v));
  return s;
}

SkeletonSpec DomainSkeleton::feature_spec() const {
  SkeletonSpec s = spec();
  const Mesh& m = d_->mesh();
  std::erase_if(s.bone_edges, [&](const std::pair<int, int>& ab) {
    return m.is_boundary(m.edge_handle(find_domain_halfedge(m, ab.first, ab.second)));
  });
  return s;
}

int domain_vertex_of(const Domain& d, const LinkPoint& lp) {
  const auto& c = d.corners(lp.face);
  for (int k = 0; k < 3; ++k)
    if (lp.bary[(k + 1) % 3] <= kZero && lp.bary[(k + 2) % 3] <= kZero) return c[k];
  return -1;
}

std::optional<BonePoint> bone_point_of(const Domain& d, const DomainSkeleton& s,
                                       const LinkPoint& lp) {
  const int v = domain_vertex_of(d, lp);
  if (v >= 0) {
    if (!s.on_skeleton(v)) return std::nullopt;
    const auto& out = s.bone_halfedges(v);
    return BonePoint{out.empty() ? HalfedgeHandle() : out.front(), 0.0};
  }
  const Mesh& m = d.mesh();
  const auto& c = d.corners(lp.face);
  for (int k = 0; k < 3; ++k) {
    // The edge (c[k], c[k+1]) is the one opposite corner k+2.
    if (lp.bary[(k + 2) % 3] > kZero) continue;
    const HalfedgeHandle h = m.find_halfedge(VertexHandle(c[k]), VertexHandle(c[(k + 1) % 3]));
    if (!h.is_valid() || !s.is_bone(h)) return std::nullopt;
    const double a = lp.bary[k], b = lp.bary[(k + 1) % 3];
    return BonePoint{h, b / (a + b)};
  }
  return std::nullopt;
}

LinkPoint link_on_edge(const Domain& d, HalfedgeHandle h, double t) {
  const Mesh& m = d.mesh();
  FaceHandle f = m.face_handle(h);
  if (!f.is_valid()) f = m.face_handle(m.opposite_halfedge_handle(h));
  const int from = m.from_vertex_handle(h).idx(), to = m.to_vertex_handle(h).idx();
  LinkPoint lp;
  lp.face = f.idx();
  lp.bary = Vec3(0, 0, 0);
  const auto& c = d.corners(lp.face);
  for (int k = 0; k < 3; ++k) {
    if (c[k] == from) lp.bary[k] = 1.0 - t;
    if (c[k] == to) lp.bary[k] = t;
  }
  return lp;
}

std::vector<HalfedgeHandle> walk_directions(const Domain& d, const DomainSkeleton& s,
                                            const BonePoint& p) {
  if (!p.h.is_valid()) return {};
  if (p.t > 0) return {p.h, d.mesh().opposite_halfedge_handle(p.h)};
  return s.bone_halfedges(d.mesh().from_vertex_handle(p.h).idx());
}

std::optional<std::vector<BoneSegment>> walk_bones(
    const Domain& d, const DomainSkeleton& s, const BonePoint& start, HalfedgeHandle first,
    const std::function<bool(const BoneSegment&)>& visit, int max_segments) {
  const Mesh& m = d.mesh();
  std::vector<BoneSegment> path;
  BoneSegment seg{first, 0.0, 1.0, 0.0};
  if (start.t > 0) seg.t0 = first == start.h ? start.t : 1.0 - start.t;
  for (int i = 0; i < max_segments; ++i) {
    path.push_back(seg);
    if (visit(seg)) return path;
    const int end = m.to_vertex_handle(seg.h).idx();
    if (s.is_corner(end) || s.bone_degree(end) != 2) return std::nullopt;
    const auto& out = s.bone_halfedges(end);
    const HalfedgeHandle back = m.opposite_halfedge_handle(seg.h);
    const HalfedgeHandle next = out[0] == back ? out[1] : out[0];
    const double length = m.calc_edge_length(seg.h) * (seg.t1 - seg.t0);
    if (next == first) return std::nullopt;  // a closed loop with nothing on it
    seg = BoneSegment{next, 0.0, 1.0, seg.arc_start + length};
  }
  return std::nullopt;
}

}  // namespace dynremesh
