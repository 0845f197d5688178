#pragma once
// The valences of M's vertices, kept by a Hub client that knows how each operator changes them
// (thesis A.4), so the flip strategy never enumerates 1-rings.
#include <vector>

#include "core/dynamic.h"

namespace dynremesh {

class ValenceStore : public InfoBase {
 public:
  explicit ValenceStore(const Mesh& mesh);
  int valence(VertexHandle v) const { return valence_[v.idx()]; }
  // The valence a vertex should have: 6 inside, 4 on the boundary (Euler's formula).
  int target(VertexHandle v) const { return mesh_.is_boundary(v) ? 4 : 6; }

  void post_flip(const OpData& d) override;
  void post_split(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  void post_face_split(const OpData& d) override;

 private:
  void recount(VertexHandle v);
  const Mesh& mesh_;
  std::vector<int> valence_;
};

}  // namespace dynremesh
