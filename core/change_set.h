#pragma once
// What one step() changed, exactly: the service streams this as a delta, so it must be complete.
// Element ids are M's handle indices, stable during a session because M is only garbage collected
// by an explicit compact().
#include <cstdint>
#include <span>
#include <vector>

#include "core/dynamic.h"

namespace dynremesh {

struct StepCounts {
  std::size_t splits = 0, collapses = 0, flips = 0, face_splits = 0;
  std::size_t moves = 0, vetoed_moves = 0, skipped_vertices = 0;
  std::size_t cache_hits = 0, cache_misses = 0, param_failures = 0;
  // Of the hits, those the fixed map served (a whole region's or a modeling region's map).
  std::size_t fixed_map_hits = 0;
  // Vertices the step worked on: all live ones, unless the focus or the active set restricted it.
  std::size_t active_vertices = 0;
  // Vertices the active set's probe asked where relaxing would take them (active_set.h).
  std::size_t probed_vertices = 0;
};

struct ChangeSet {
  int iteration = 0;
  // Net changes against the state before the step, sorted by id.
  std::vector<int> vertices_added, vertices_removed, vertices_moved;
  // faces_added: new faces and faces whose corners changed (an upsert by id); faces_removed: gone.
  std::vector<int> faces_added, faces_removed;
  StepCounts counts;
  double max_relaxation = 0;  // longest 3D move of a vertex in this step
  std::size_t num_vertices = 0, num_faces = 0;

  bool topology_changed() const { return counts.splits + counts.collapses + counts.flips > 0; }
};

// The Hub client that records a ChangeSet. begin() starts a step, finish() returns the net result.
class ChangeRecorder : public InfoBase {
 public:
  explicit ChangeRecorder(const Mesh& mesh) : mesh_(mesh) {}
  void begin();
  ChangeSet finish();

  // What was recorded after a mark, as appended (unsorted, repeats possible): for a pass that
  // need only look again where the passes before it changed something (dcm.cpp's sliver passes).
  struct Mark {
    std::size_t moved = 0, faces = 0;
  };
  Mark mark() const { return {v_moved_.size(), f_changed_.size()}; }
  // Vertices moved since m.
  std::span<const int> moved_since(Mark m) const {
    return std::span<const int>(v_moved_).subspan(m.moved);
  }
  // Faces made, or whose corners changed, since m.
  std::span<const int> faces_changed_since(Mark m) const {
    return std::span<const int>(f_changed_).subspan(m.faces);
  }

  void post_flip(const OpData& d) override;
  void post_split(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  void post_face_split(const OpData& d) override;
  void post_move(const OpData& d) override;
  void domain_moved(const DomainChange& change) override;  // re-lifted vertices moved

 private:
  void face_changed(FaceHandle f);
  void faces_around(VertexHandle v);
  const Mesh& mesh_;
  std::size_t vertices_before_ = 0, faces_before_ = 0;
  // Appended during the step (cheap on the hot path), sorted and deduplicated in finish().
  std::vector<int> v_new_, v_removed_, v_moved_, f_changed_, f_removed_;
};

}  // namespace dynremesh
