#pragma once
// The quality figures every frame carries (smallest angle, mean triangle quality Q, share of
// valence-6 vertices, mean edge length, counts), kept per face, vertex and edge between frames.
// Measuring them over all of M took 50-60 ms per frame on a 110k-face session, more than an
// active-set iteration itself; after a step only what its ChangeSet touched is measured again
// (faces it added or changed, faces around moved and new vertices, their corners and those
// corners' edges). The figures are then summed over the kept values in id order, so they are
// exactly element_quality's (core/quality.h).
#include <cstddef>
#include <optional>
#include <vector>

#include "core/change_set.h"
#include "core/mesh.h"

namespace dynremesh::service {

struct FrameFigures {
  double min_angle = 0, mean_quality = 0, percent_valence_6 = 0, mean_edge_length = 0;
  std::size_t vertices = 0, faces = 0;
};

class FrameQuality {
 public:
  // M changed outside a step (an edit, snapping): the next call measures everything.
  void invalidate() { valid_ = false; }
  // The figures of `mesh`. `step`: what the step since the last call changed; null (or after
  // invalidate()): everything is measured again.
  FrameFigures figures(const Mesh& mesh, const ChangeSet* step);

 private:
  void measure_all(const Mesh& mesh);
  void measure_face(const Mesh& mesh, FaceHandle f);
  void measure_vertex(const Mesh& mesh, VertexHandle v);
  void measure_edge(const Mesh& mesh, EdgeHandle e);
  FrameFigures sum(const Mesh& mesh) const;

  bool valid_ = false;
  // By face id: Q and the smallest angle (none: degenerate).
  std::vector<double> face_quality_;
  std::vector<std::optional<double>> face_min_angle_;
  // By vertex id: 0 in no face, 1 boundary, 2 interior, 3 interior of valence 6.
  std::vector<char> vertex_class_;
  std::vector<std::optional<double>> edge_length_;  // by edge id; none: bounds no face
};

}  // namespace dynremesh::service
