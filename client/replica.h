#pragma once
// A subscriber's copy of a session's mesh, rebuilt by stable id from Attach frames (keyframe,
// then deltas; see proto/dynremesh/v1/remesh.proto for the encoding).
#include <array>
#include <cstdint>
#include <stdexcept>
#include <utility>
#include <vector>

#include "codec/codec.h"
#include "core/mesh.h"
#include "dynremesh/v1/remesh.pb.h"

namespace dynremesh::client {

// A frame that does not fit the replica (decoding failed, unknown ids, counts disagree).
class ReplicaError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Replica {
 public:
  // Applies one frame; frames must come in stream order, the first being a keyframe.
  // Throws ReplicaError; the replica is then unusable.
  void apply(const v1::Frame& frame);

  bool has_vertex(std::uint32_t id) const { return id < has_.size() && has_[id]; }
  bool has_face(std::uint32_t id) const { return id < faces_.size() && faces_[id][0] != kNone; }
  wire::Float3 position(std::uint32_t id) const { return quant_.dequantize(q_.at(id)); }
  const wire::QPos& quantized(std::uint32_t id) const { return q_.at(id); }
  // Canonical corner ids (smallest first, orientation kept).
  const wire::Tri& face(std::uint32_t id) const { return faces_.at(id); }
  std::size_t vertex_id_bound() const { return has_.size(); }
  std::size_t face_id_bound() const { return faces_.size(); }
  std::size_t num_vertices() const { return num_vertices_; }
  std::size_t num_faces() const { return num_faces_; }
  const wire::Quantization& quantization() const { return quant_; }
  const v1::Frame& last_frame() const { return last_; }  // without its patch
  // M's skeleton as the server last sent it: bone edges (smaller id first, sorted) and corners.
  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bone_edges() const { return bones_; }
  const std::vector<std::uint32_t>& corners() const { return corners_; }

  // A compact mesh (ids renumbered in id order) for saving.
  Mesh to_mesh() const;

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  void upsert_vertex(std::uint32_t id, const wire::Float3& p);
  void apply_skeleton(const v1::SkeletonState& s);
  std::vector<wire::QPos> q_;  // positions on the session's grid
  std::vector<std::uint8_t> has_;
  std::vector<wire::Tri> faces_;
  std::size_t num_vertices_ = 0, num_faces_ = 0;
  wire::Quantization quant_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bones_;
  std::vector<std::uint32_t> corners_;
  bool started_ = false;
  v1::Frame last_;
};

}  // namespace dynremesh::client
