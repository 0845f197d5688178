#pragma once
// The number of live vertices and faces of M, kept by the Hub's calls instead of counted.
//
// M is never garbage-collected while it is remeshed (handles are stable; Remesher::result makes
// a compact copy), so its arrays keep the deleted elements of every collapse, and counting the
// live ones meant a walk over all of M. A region's step on igea (a 1717-face ball in a mesh of
// 269k faces) spent more time counting in that walk than relaxing the region. Every change of
// connectivity goes through Dynamic (thesis App. A), and only a half-edge collapse deletes: one
// vertex and the faces beside the collapsed edge (one at the boundary). Splits only append.
#include "core/dynamic.h"
#include "core/mesh.h"

namespace dynremesh {

class ElementCounts : public InfoBase {
 public:
  // Counts the deleted elements `mesh` has now (none for a compact mesh).
  explicit ElementCounts(const Mesh& mesh) : mesh_(mesh) {
    if (!mesh.has_vertex_status() || !mesh.has_face_status()) return;
    for (auto v : mesh.all_vertices()) deleted_vertices_ += mesh.status(v).deleted();
    for (auto f : mesh.all_faces()) deleted_faces_ += mesh.status(f).deleted();
  }
  std::size_t vertices() const { return mesh_.n_vertices() - deleted_vertices_; }
  std::size_t faces() const { return mesh_.n_faces() - deleted_faces_; }

  void post_collapse(const OpData& d) override {
    ++deleted_vertices_;
    for (FaceHandle f : d.removed_faces) deleted_faces_ += f.is_valid();
  }

 private:
  const Mesh& mesh_;
  std::size_t deleted_vertices_ = 0, deleted_faces_ = 0;
};

}  // namespace dynremesh
