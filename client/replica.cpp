#include "client/replica.h"

#include <algorithm>
#include <numeric>
#include <string>

namespace dynremesh::client {

void Replica::upsert_vertex(std::uint32_t id, const wire::Float3& p) {
  if (id >= has_.size()) {
    has_.resize(id + 1, 0);
    q_.resize(id + 1);
  }
  if (!has_[id]) ++num_vertices_;
  has_[id] = 1;
  q_[id] = quant_.quantize(p[0], p[1], p[2]);  // exact: p is on the grid
}

void Replica::apply(const v1::Frame& frame) {
  if (frame.kind() == v1::Frame::KIND_KEYFRAME) {
    *this = Replica();
    started_ = true;
    const auto& q = frame.quantization();
    quant_.origin = {q.origin_x(), q.origin_y(), q.origin_z()};
    quant_.range = q.range();
    quant_.bits = static_cast<int>(q.bits());
  } else if (!started_) {
    throw ReplicaError("the first frame is not a keyframe");
  }
  const auto& p = frame.patch();
  for (std::uint32_t f : p.removed_face_ids()) {
    if (!has_face(f)) throw ReplicaError("removed face " + std::to_string(f) + " is unknown");
    faces_[f][0] = kNone;
    --num_faces_;
  }
  for (std::uint32_t v : p.removed_vertex_ids()) {
    if (!has_vertex(v)) throw ReplicaError("removed vertex " + std::to_string(v) + " is unknown");
    has_[v] = 0;
    --num_vertices_;
  }
  try {
    if (!p.faces_draco().empty()) {
      const wire::Geometry g = wire::decode(p.faces_draco(), true);
      for (std::size_t i = 0; i < g.positions.size(); ++i) upsert_vertex(g.ids[i], g.positions[i]);
      std::vector<wire::Tri> tris;
      tris.reserve(g.faces.size());
      for (const auto& t : g.faces)
        tris.push_back(wire::canonical({g.ids[t[0]], g.ids[t[1]], g.ids[t[2]]}));
      std::sort(tris.begin(), tris.end());
      if (tris.size() != static_cast<std::size_t>(p.face_id_deltas_size()))
        throw ReplicaError("patch has " + std::to_string(tris.size()) + " faces but " +
                           std::to_string(p.face_id_deltas_size()) + " face ids");
      std::int64_t next = 0;
      for (std::size_t i = 0; i < tris.size(); ++i) {
        next += p.face_id_deltas(static_cast<int>(i));
        if (next < 0 || next >= (std::int64_t{1} << 31)) throw ReplicaError("face id out of range");
        const auto id = static_cast<std::uint32_t>(next);
        if (id >= faces_.size()) faces_.resize(id + 1, wire::Tri{kNone, kNone, kNone});
        if (faces_[id][0] == kNone) ++num_faces_;
        faces_[id] = tris[i];
      }
    } else if (p.face_id_deltas_size() > 0) {
      throw ReplicaError("face ids without faces");
    }
    if (!p.moved_draco().empty()) {
      std::vector<std::uint32_t> ids;
      std::vector<wire::Displacement> d;
      wire::decode_displacements(p.moved_draco(), &ids, &d);
      if (ids.size() != p.num_moved()) throw ReplicaError("moved point count disagrees");
      const std::int32_t max_q = static_cast<std::int32_t>((1u << quant_.bits) - 1u);
      for (std::size_t i = 0; i < ids.size(); ++i) {
        if (!has_vertex(ids[i]))
          throw ReplicaError("moved vertex " + std::to_string(ids[i]) + " is unknown");
        auto& q = q_[ids[i]];
        for (int k = 0; k < 3; ++k) {
          const std::int32_t v = static_cast<std::int32_t>(q[k]) + d[i][k];
          if (v < 0 || v > max_q)
            throw ReplicaError("moved vertex " + std::to_string(ids[i]) + " leaves the box");
          q[k] = static_cast<std::uint16_t>(v);
        }
      }
    }
  } catch (const wire::CodecError& e) {
    throw ReplicaError(std::string("frame ") + std::to_string(frame.frame_number()) + ": " +
                       e.what());
  }
  if (p.has_skeleton()) apply_skeleton(p.skeleton());
  if (num_vertices_ != frame.num_vertices() || num_faces_ != frame.num_faces())
    throw ReplicaError("after frame " + std::to_string(frame.frame_number()) + ": " +
                       std::to_string(num_vertices_) + " vertices / " + std::to_string(num_faces_) +
                       " faces, the server says " + std::to_string(frame.num_vertices()) + " / " +
                       std::to_string(frame.num_faces()));
  last_ = frame;
  last_.clear_patch();
}

void Replica::apply_skeleton(const v1::SkeletonState& s) {
  if (s.bone_edges_size() % 2 != 0)
    throw ReplicaError("skeleton: an odd number of bone edge ids (" +
                       std::to_string(s.bone_edges_size()) + ")");
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bones;
  bones.reserve(static_cast<std::size_t>(s.bone_edges_size() / 2));
  for (int i = 0; i < s.bone_edges_size(); i += 2) {
    const std::uint32_t a = s.bone_edges(i), b = s.bone_edges(i + 1);
    if (!has_vertex(a) || !has_vertex(b))
      throw ReplicaError("skeleton: bone edge " + std::to_string(i / 2) + " (" + std::to_string(a) +
                         ", " + std::to_string(b) + ") names an unknown vertex");
    bones.emplace_back(a, b);
  }
  std::vector<std::uint32_t> corners(s.corners().begin(), s.corners().end());
  for (std::uint32_t v : corners)
    if (!has_vertex(v))
      throw ReplicaError("skeleton: corner " + std::to_string(v) + " is an unknown vertex");
  bones_ = std::move(bones);
  corners_ = std::move(corners);
}

Mesh Replica::to_mesh() const {
  Mesh m;
  std::vector<VertexHandle> handle(has_.size());
  for (std::size_t v = 0; v < has_.size(); ++v)
    if (has_[v]) {
      const wire::Float3 p = quant_.dequantize(q_[v]);
      handle[v] = m.add_vertex(Vec3(p[0], p[1], p[2]));
    }
  for (const auto& f : faces_)
    if (f[0] != kNone) m.add_face(handle[f[0]], handle[f[1]], handle[f[2]]);
  return m;
}

}  // namespace dynremesh::client
