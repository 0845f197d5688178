#pragma once
// Keeps the link property of M in step with M's operators (a Hub client): a split vertex starts
// at its parent's link point, a moved vertex takes the link point the relaxation located.
#include "core/dynamic.h"

namespace dynremesh {

class LinkUpkeep : public InfoBase {
 public:
  LinkUpkeep(Mesh& mesh, LinkProperty link) : mesh_(mesh), link_(link) {}
  void post_split(const OpData& d) override {
    mesh_.property(link_, d.new_vertex) = mesh_.property(link_, d.vertex);
  }
  void post_move(const OpData& d) override { mesh_.property(link_, d.vertex) = d.link; }
  void post_face_split(const OpData& d) override { mesh_.property(link_, d.new_vertex) = d.link; }

 private:
  Mesh& mesh_;
  LinkProperty link_;
};

}  // namespace dynremesh
