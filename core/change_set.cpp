#include "core/change_set.h"

#include <algorithm>

namespace dynremesh {

void ChangeRecorder::begin() {
  vertices_before_ = mesh_.n_vertices();
  faces_before_ = mesh_.n_faces();
  v_new_.clear();
  v_removed_.clear();
  v_moved_.clear();
  f_changed_.clear();
  f_removed_.clear();
}

void ChangeRecorder::face_changed(FaceHandle f) { f_changed_.push_back(f.idx()); }

void ChangeRecorder::faces_around(VertexHandle v) {
  for (auto f : mesh_.vf_range(v)) face_changed(f);
}

void ChangeRecorder::post_flip(const OpData& d) {
  const auto h = mesh_.halfedge_handle(d.edge, 0);
  face_changed(mesh_.face_handle(h));
  face_changed(mesh_.face_handle(mesh_.opposite_halfedge_handle(h)));
}

void ChangeRecorder::post_split(const OpData& d) {
  v_new_.push_back(d.new_vertex.idx());
  faces_around(d.new_vertex);
}

void ChangeRecorder::post_collapse(const OpData& d) {
  v_removed_.push_back(d.vertex.idx());
  for (auto f : d.removed_faces)
    if (f.is_valid()) f_removed_.push_back(f.idx());
  faces_around(d.quad[1]);
}

void ChangeRecorder::post_face_split(const OpData& d) {
  v_new_.push_back(d.new_vertex.idx());
  faces_around(d.new_vertex);
}

void ChangeRecorder::post_move(const OpData& d) {
  // Only the vertex: the faces around it keep their ids and corners.
  v_moved_.push_back(d.vertex.idx());
}

void ChangeRecorder::domain_moved(const DomainChange& change) {
  for (auto v : change.relifted) v_moved_.push_back(v.idx());
}

namespace {
void sort_unique(std::vector<int>& ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
}
}  // namespace

ChangeSet ChangeRecorder::finish() {
  for (auto* ids : {&v_new_, &v_removed_, &v_moved_, &f_changed_, &f_removed_}) sort_unique(*ids);
  ChangeSet cs;
  const auto existed_v = [&](int i) { return static_cast<std::size_t>(i) < vertices_before_; };
  const auto existed_f = [&](int i) { return static_cast<std::size_t>(i) < faces_before_; };
  for (int v : v_new_)
    if (!mesh_.status(VertexHandle(v)).deleted()) cs.vertices_added.push_back(v);
  for (int v : v_removed_)
    if (existed_v(v)) cs.vertices_removed.push_back(v);
  for (int v : v_moved_)
    if (existed_v(v) && !mesh_.status(VertexHandle(v)).deleted()) cs.vertices_moved.push_back(v);
  for (int f : f_removed_)
    if (existed_f(f)) cs.faces_removed.push_back(f);
  for (int f : f_changed_) {
    if (mesh_.status(FaceHandle(f)).deleted()) {
      if (existed_f(f) && !std::binary_search(f_removed_.begin(), f_removed_.end(), f))
        cs.faces_removed.push_back(f);
      continue;
    }
    cs.faces_added.push_back(f);
  }
  std::sort(cs.faces_removed.begin(), cs.faces_removed.end());
  return cs;
}

}  // namespace dynremesh
