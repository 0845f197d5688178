#include "core/valence_store.h"

namespace dynremesh {

ValenceStore::ValenceStore(const Mesh& mesh) : mesh_(mesh), valence_(mesh.n_vertices(), 0) {
  for (auto v : mesh.vertices()) valence_[v.idx()] = static_cast<int>(mesh.valence(v));
}

void ValenceStore::recount(VertexHandle v) {
  if (static_cast<std::size_t>(v.idx()) >= valence_.size()) valence_.resize(v.idx() + 1, 0);
  valence_[v.idx()] = static_cast<int>(mesh_.valence(v));
}

void ValenceStore::post_flip(const OpData& d) {
  // Edge a-b becomes c-d: a and b lose one neighbour, c and d gain one.
  --valence_[d.quad[0].idx()];
  --valence_[d.quad[1].idx()];
  ++valence_[d.quad[2].idx()];
  ++valence_[d.quad[3].idx()];
}

void ValenceStore::post_split(const OpData& d) {
  recount(d.new_vertex);
  for (int k = 2; k < 4; ++k)
    if (d.quad[k].is_valid()) ++valence_[d.quad[k].idx()];
}

void ValenceStore::post_collapse(const OpData& d) {
  // The kept vertex inherits the removed one's neighbours; the two opposite vertices lose one.
  recount(d.quad[1]);
  for (int k = 2; k < 4; ++k)
    if (d.quad[k].is_valid()) recount(d.quad[k]);
}

void ValenceStore::post_face_split(const OpData& d) {
  recount(d.new_vertex);
  for (auto v : mesh_.vv_range(d.new_vertex)) ++valence_[v.idx()];
}

}  // namespace dynremesh
