#pragma once
// Delta encoding of the service (see proto/dynremesh/v1/remesh.proto for the wire format).
// MeshState is an immutable, quantized picture of M by stable id, taken after each step;
// SubscriberView is what one subscriber has received. make_patch() brings a view up to a state and
// writes the difference, so each subscriber's delta is against what *it* last received.
#include <array>
#include <cstdint>
#include <vector>

#include "codec/codec.h"
#include "core/change_set.h"
#include "core/mesh.h"
#include "core/skeleton.h"
#include "dynremesh/v1/remesh.pb.h"

namespace dynremesh::service {

inline constexpr std::int32_t kNoFace = -1;
using FaceCorners = std::array<std::int32_t, 3>;  // canonical vertex ids; [0] == kNoFace: none

struct MeshState {
  std::vector<wire::QPos> q;        // by vertex id (valid where alive)
  std::vector<std::uint8_t> alive;  // by vertex id
  std::vector<FaceCorners> faces;   // by face id
  std::size_t num_vertices = 0, num_faces = 0;
  // M's skeleton: bone edges as sorted id pairs (flattened), corners sorted.
  std::vector<std::uint32_t> bones, corners;
};

// The session's fixed quantization box for a mesh: its bounding box grown by 5 %.
wire::Quantization quantization_for(const Mesh& mesh);

// The quantized picture of `mesh` (deleted elements skipped; ids are handle indices), with its
// skeleton when one is given.
MeshState capture(const Mesh& mesh, const wire::Quantization& quant,
                  const Skeleton* skeleton = nullptr);

// Brings `s`, the picture of M before a step, up to M after it, touching only what the step's
// ChangeSet names (positions and faces it changed, bone edges and corners among the vertices of
// changed faces): the same MeshState capture(mesh, quant, skeleton) gives, for the cost of the
// change instead of a walk over every vertex and face. `s` must have been taken with the same
// quantization, and with a skeleton exactly when `skeleton` is given.
void update_capture(MeshState& s, const Mesh& mesh, const wire::Quantization& quant,
                    const ChangeSet& step, const Skeleton* skeleton = nullptr);

struct SubscriberView {
  std::vector<wire::QPos> q;
  std::vector<std::uint8_t> has;
  std::vector<FaceCorners> faces;
  std::size_t num_vertices = 0, num_faces = 0;
  std::vector<std::uint32_t> bones, corners;
  bool has_skeleton = false;
};

struct PatchStats {
  std::size_t faces_upserted = 0, faces_removed = 0, vertices_sent = 0, vertices_moved = 0,
              vertices_removed = 0;
  bool skeleton_sent = false;
  bool empty() const {
    return !skeleton_sent &&
           faces_upserted + faces_removed + vertices_sent + vertices_moved + vertices_removed == 0;
  }
};

// Writes into `patch` what turns `view` into `now` and updates `view` accordingly.
PatchStats make_patch(const MeshState& now, SubscriberView& view, const wire::Quantization& quant,
                      v1::MeshPatch* patch);

}  // namespace dynremesh::service
