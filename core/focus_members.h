#pragma once
// The M vertices whose link point lies on a focus face of D (Remesher::focus_on: a region's
// faces, a modeling edit's), kept by the Hub's calls instead of found by a walk over all of M.
//
// A focused step starts from these vertices (and marks rings around them). Finding them meant
// reading every vertex's link at every step: on igea (134k vertices) with a 1717-face region,
// that walk and its neighbours took more of a step than the region's relaxation. The link of a
// vertex changes only through Dynamic (LinkUpkeep: a move, a split, a face split) and a vertex
// leaves M only by a collapse, so this client sees every change of membership; it is registered
// after LinkUpkeep, so the link it reads is already the new one. A change of the focus faces
// themselves marks the members stale: the next members() finds them again by one walk.
#include <vector>

#include "core/dynamic.h"
#include "core/link.h"
#include "core/mesh.h"

namespace dynremesh {

class FocusMembers : public InfoBase {
 public:
  FocusMembers(const Mesh& mesh, LinkProperty link) : mesh_(mesh), link_(link) {}

  // The focus faces (by D face, 1 = in focus) changed: the members are found again when next
  // asked. `faces` must outlive this client's use (the Remesher's own focus flags).
  void faces_changed(const std::vector<char>* faces) {
    faces_ = faces;
    stale_ = true;
  }
  // The live members, ascending (const: what it changes is its own cache of them).
  std::vector<VertexHandle> members() const;

  void post_move(const OpData& d) override { update(d.vertex); }
  void post_split(const OpData& d) override { update(d.new_vertex); }
  void post_face_split(const OpData& d) override { update(d.new_vertex); }
  void post_collapse(const OpData& d) override { update(d.vertex); }

 private:
  bool over_focus(VertexHandle v) const;
  void update(VertexHandle v);

  const Mesh& mesh_;
  LinkProperty link_;
  const std::vector<char>* faces_ = nullptr;
  mutable bool stale_ = true;
  mutable std::vector<char> member_;  // by vertex id
  mutable std::vector<int> listed_;  // member ids as they joined, unsorted; may repeat or have left
};

}  // namespace dynremesh
