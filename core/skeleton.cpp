#include "core/skeleton.h"

#include <algorithm>
#include <map>

namespace dynremesh {

Skeleton::Skeleton(Mesh& m, const Domain& d, DomainSkeleton& ds, LinkProperty link)
    : m_(m), d_(d), ds_(&ds), link_(link) {
  grow();
}

void Skeleton::grow() {
  bone_.resize(m_.n_edges(), 0);
  role_.resize(m_.n_vertices(), SkeletonRole::Free);
  user_corner_.resize(m_.n_vertices(), 0);
  pinned_.resize(m_.n_vertices(), 0);
}

int Skeleton::bone_degree(VertexHandle v) const {
  int n = 0;
  for (auto e : m_.ve_range(v)) n += bone_[e.idx()];
  return n;
}

std::pair<VertexHandle, VertexHandle> Skeleton::bone_neighbors(VertexHandle v) const {
  VertexHandle found[2];
  int n = 0;
  for (auto h : m_.voh_range(v)) {
    if (!bone_[m_.edge_handle(h).idx()]) continue;
    if (n == 2) return {VertexHandle(), VertexHandle()};
    found[n++] = m_.to_vertex_handle(h);
  }
  if (n != 2) return {VertexHandle(), VertexHandle()};
  return {found[0], found[1]};
}

std::size_t Skeleton::num_bone_edges() const {
  std::size_t n = 0;
  for (auto e : m_.edges()) n += bone_[e.idx()];
  return n;
}

std::size_t Skeleton::num_corners() const {
  std::size_t n = 0;
  for (auto v : m_.vertices()) n += role_[v.idx()] == SkeletonRole::Corner;
  return n;
}

bool Skeleton::on_domain_skeleton(VertexHandle v) const {
  return bone_point_of(d_, *ds_, m_.property(link_, v)).has_value();
}

void Skeleton::update_role(VertexHandle v) {
  if (!v.is_valid() || m_.status(v).deleted()) return;
  const int degree = bone_degree(v);
  SkeletonRole r = SkeletonRole::Free;
  if (user_corner_[v.idx()] || pinned_[v.idx()] || (degree != 0 && degree != 2))
    r = SkeletonRole::Corner;
  else if (degree == 2)
    // A bone vertex must be able to slide along D's bones; one that is not on them (an M edge
    // the user tagged across a smooth region) is pinned instead.
    r = on_domain_skeleton(v) ? SkeletonRole::Bone : SkeletonRole::Corner;
  role_[v.idx()] = r;
}

namespace {
// A D corner that M's bone count alone would not make one: on a bone line (degree 2: tagged or a
// sharp bend), or a vertex the user tagged away from any bone (degree 0, which would otherwise
// stay free).
bool is_tagged_corner(const DomainSkeleton& ds, int v) {
  const int degree = ds.bone_degree(v);
  return ds.is_corner(v) && (degree == 2 || degree == 0);
}
}  // namespace

void Skeleton::init_identity() {
  grow();
  const Mesh& dm = d_.mesh();
  for (auto e : m_.edges()) {
    const auto h = m_.halfedge_handle(e, 0);
    const auto dh = dm.find_halfedge(VertexHandle(m_.from_vertex_handle(h).idx()),
                                     VertexHandle(m_.to_vertex_handle(h).idx()));
    bone_[e.idx()] = dh.is_valid() && ds_->is_bone(dh);
  }
  for (auto v : m_.vertices()) {
    user_corner_[v.idx()] = is_tagged_corner(*ds_, v.idx());
    update_role(v);
  }
}

namespace {
// Where the M vertices on D's skeleton are: by D vertex, and by D edge with their parameter
// along the edge's first halfedge.
struct SkeletonIndex {
  std::multimap<int, VertexHandle> at_vertex;
  std::multimap<int, std::pair<double, VertexHandle>> on_edge;
};
}  // namespace

void Skeleton::classify_from_link() {
  grow();
  const Mesh& dm = d_.mesh();
  SkeletonIndex index;
  std::vector<std::pair<VertexHandle, BonePoint>> candidates;
  for (auto v : m_.vertices()) {
    const LinkPoint& lp = m_.property(link_, v);
    auto bp = bone_point_of(d_, *ds_, lp);
    if (!bp) continue;
    candidates.emplace_back(v, *bp);
    const int dv = domain_vertex_of(d_, lp);
    if (dv >= 0) {
      index.at_vertex.emplace(dv, v);
    } else {
      const auto e = dm.edge_handle(bp->h);
      const double t = dm.halfedge_handle(e, 0) == bp->h ? bp->t : 1.0 - bp->t;
      index.on_edge.emplace(e.idx(), std::make_pair(t, v));
    }
  }
  // The first M vertex met on a segment of a walk (beyond its start).
  auto first_on = [&](const BoneSegment& s, VertexHandle self) -> VertexHandle {
    const auto e = dm.edge_handle(s.h);
    const bool forward = dm.halfedge_handle(e, 0) == s.h;
    VertexHandle best;
    double best_t = 2.0;
    auto [lo, hi] = index.on_edge.equal_range(e.idx());
    for (auto it = lo; it != hi; ++it) {
      const double t = forward ? it->second.first : 1.0 - it->second.first;
      if (it->second.second != self && t > s.t0 && t < best_t) best_t = t, best = it->second.second;
    }
    if (best.is_valid()) return best;
    auto [vlo, vhi] = index.at_vertex.equal_range(dm.to_vertex_handle(s.h).idx());
    for (auto it = vlo; it != vhi; ++it)
      if (it->second != self) return it->second;
    return VertexHandle();
  };
  std::fill(bone_.begin(), bone_.end(), 0);
  for (const auto& [v, bp] : candidates) {
    for (auto dir : walk_directions(d_, *ds_, bp)) {
      VertexHandle reached;
      walk_bones(d_, *ds_, bp, dir, [&](const BoneSegment& s) {
        reached = first_on(s, v);
        return reached.is_valid();
      });
      if (!reached.is_valid()) continue;
      const auto h = m_.find_halfedge(v, reached);
      if (h.is_valid()) bone_[m_.edge_handle(h).idx()] = 1;
    }
  }
  for (auto v : m_.vertices()) {
    const int dv = domain_vertex_of(d_, m_.property(link_, v));
    user_corner_[v.idx()] = dv >= 0 && is_tagged_corner(*ds_, dv);
    update_role(v);
  }
}

void Skeleton::set_user_corner(VertexHandle v, bool corner) {
  pinned_[v.idx()] = corner;
  update_role(v);
}

void Skeleton::set_bone(EdgeHandle e, bool bone) {
  bone_[e.idx()] = bone;
  const auto h = m_.halfedge_handle(e, 0);
  update_role(m_.from_vertex_handle(h));
  update_role(m_.to_vertex_handle(h));
}

bool Skeleton::pre_flip(const OpData& d) { return !bone_[d.edge.idx()]; }

bool Skeleton::collapse_ok(HalfedgeHandle h) const {
  const SkeletonRole r = role_[m_.from_vertex_handle(h).idx()];
  if (r == SkeletonRole::Corner) return false;
  return r != SkeletonRole::Bone || bone_[m_.edge_handle(h).idx()];
}

bool Skeleton::pre_collapse(const OpData& d) {
  const VertexHandle from = d.quad[0], to = d.quad[1];
  if (!collapse_ok(d.halfedge)) return false;
  for (int k = 0; k < 2; ++k) {
    const VertexHandle c = d.quad[2 + k];
    merged_bone_[k] = false;
    if (!c.is_valid()) continue;
    const bool from_c = bone_[m_.edge_handle(m_.find_halfedge(from, c)).idx()];
    const bool to_c = bone_[m_.edge_handle(m_.find_halfedge(to, c)).idx()];
    if (from_c && to_c) return false;  // two bone edges would merge into one
    merged_bone_[k] = from_c || to_c;
  }
  return true;
}

void Skeleton::post_collapse(const OpData& d) {
  const VertexHandle to = d.quad[1];
  for (int k = 0; k < 2; ++k) {
    const VertexHandle c = d.quad[2 + k];
    if (!c.is_valid()) continue;
    const auto h = m_.find_halfedge(to, c);
    if (h.is_valid()) bone_[m_.edge_handle(h).idx()] = merged_bone_[k];
    update_role(c);
  }
  update_role(to);
}

bool Skeleton::pre_move(const OpData& d) {
  switch (role_[d.vertex.idx()]) {
    case SkeletonRole::Corner:
      return false;
    case SkeletonRole::Bone:
      return bone_point_of(d_, *ds_, d.link).has_value();
    case SkeletonRole::Free:
      return true;
  }
  return true;
}

bool Skeleton::pre_split(const OpData& d) {
  // A bone edge the user pinned off D's bones has no bone of D for its new vertex to slide on.
  return !bone_[d.edge.idx()] || on_domain_skeleton(d.vertex);
}

void Skeleton::post_split(const OpData& d) {
  const bool was_bone = bone_[d.edge.idx()];
  grow();
  for (int k = 0; k < 2; ++k) {
    const auto h = m_.find_halfedge(d.new_vertex, d.quad[k]);
    if (h.is_valid()) bone_[m_.edge_handle(h).idx()] = was_bone;
  }
  update_role(d.new_vertex);
}

void Skeleton::post_face_split(const OpData&) { grow(); }

}  // namespace dynremesh
