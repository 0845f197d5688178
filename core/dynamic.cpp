#include "core/dynamic.h"

#include <algorithm>

namespace dynremesh {

void Hub::unregister_callee(InfoBase* callee) {
  callees_.erase(std::remove(callees_.begin(), callees_.end(), callee), callees_.end());
}

void Dynamic::fill_quad(HalfedgeHandle h) {
  const auto o = mesh_.opposite_halfedge_handle(h);
  data_.quad[0] = mesh_.from_vertex_handle(h);
  data_.quad[1] = mesh_.to_vertex_handle(h);
  data_.quad[2] =
      mesh_.is_boundary(h) ? VertexHandle() : mesh_.to_vertex_handle(mesh_.next_halfedge_handle(h));
  data_.quad[3] =
      mesh_.is_boundary(o) ? VertexHandle() : mesh_.to_vertex_handle(mesh_.next_halfedge_handle(o));
}

bool Dynamic::flip(EdgeHandle e) {
  if (!mesh_.is_flip_ok(e)) return false;
  data_ = OpData{};
  data_.op = Op::Flip;
  data_.edge = e;
  fill_quad(mesh_.halfedge_handle(e, 0));
  if (!info_->pre_flip(data_)) return false;
  mesh_.flip(e);
  info_->post_flip(data_);
  return true;
}

bool Dynamic::split(EdgeHandle e, VertexHandle parent) {
  data_ = OpData{};
  data_.op = Op::Split;
  data_.edge = e;
  data_.vertex = parent;
  fill_quad(mesh_.halfedge_handle(e, 0));
  data_.position = mesh_.point(parent);
  if (!info_->pre_split(data_)) return false;
  data_.new_vertex = mesh_.add_vertex(data_.position);
  mesh_.split_edge(e, data_.new_vertex);
  info_->post_split(data_);
  return true;
}

bool Dynamic::collapse(HalfedgeHandle h) {
  if (!mesh_.is_collapse_ok(h)) return false;
  data_ = OpData{};
  data_.op = Op::Collapse;
  data_.halfedge = h;
  data_.edge = mesh_.edge_handle(h);
  fill_quad(h);
  data_.vertex = mesh_.from_vertex_handle(h);
  data_.removed_faces = {mesh_.face_handle(h),
                         mesh_.face_handle(mesh_.opposite_halfedge_handle(h))};
  if (!info_->pre_collapse(data_)) return false;
  mesh_.collapse(h);
  info_->post_collapse(data_);
  return true;
}

bool Dynamic::face_split(FaceHandle f, const LinkPoint& link, const Vec3& position) {
  data_ = OpData{};
  data_.op = Op::FaceSplit;
  data_.face = f;
  data_.link = link;
  data_.position = position;
  if (!info_->pre_face_split(data_)) return false;
  // From the copy: `position` may refer into M's own point array, which add_vertex can reallocate.
  data_.new_vertex = mesh_.add_vertex(data_.position);
  mesh_.split(f, data_.new_vertex);
  info_->post_face_split(data_);
  return true;
}

std::vector<VertexHandle> Dynamic::split_1to4(FaceHandle f) {
  // Triangle (A, B, C): split AB (new m1, joined to C), then BC and CA (their new vertices join
  // m1), leaving the edge m1-C inside; flipping it to m2-m3 gives the 1-to-4 pattern. The new
  // vertices sit at their parents (A, B, C) until relaxation moves them, as for every split.
  std::array<EdgeHandle, 3> edges;
  std::array<VertexHandle, 3> corners;
  int k = 0;
  for (auto h : mesh_.fh_range(f)) {
    edges[k] = mesh_.edge_handle(h);
    corners[k] = mesh_.from_vertex_handle(h);
    ++k;
  }
  std::vector<VertexHandle> created;
  for (k = 0; k < 3; ++k) {
    if (!split(edges[k], corners[k])) return created;
    created.push_back(data_.new_vertex);
  }
  const auto inner = mesh_.find_halfedge(created[0], corners[2]);
  if (inner.is_valid()) flip(mesh_.edge_handle(inner));
  return created;
}

bool Dynamic::move(VertexHandle v, const LinkPoint& link, const Vec3& position,
                   const LocalParam* param) {
  data_ = OpData{};
  data_.op = Op::Move;
  data_.vertex = v;
  data_.link = link;
  data_.position = position;
  data_.param = param;
  if (!info_->pre_move(data_)) return false;
  mesh_.set_point(v, position);
  info_->post_move(data_);
  return true;
}

}  // namespace dynremesh
