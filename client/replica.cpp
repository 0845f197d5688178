#include "client/replica.h"

#include <algorithm>
#include <numeric>
#include <string>

namespace dynremesh::client {

void Replica::upsert_vertex(std::uint32_t id, const wire::Float3& p) {
  if (id >= has_.size()) {
    has_.resize(id + 1, 0);
    pos_.resize(id + 1);
  }
  if (!has_[id]) ++num_vertices_;
  has_[id] = 1;
  pos_[id] = p;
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
      if (tris.size() != static_cast<std::size_t>(p.face_ids_size()))
        throw ReplicaError("patch has " + std::to_string(tris.size()) + " faces but " +
                           std::to_string(p.face_ids_size()) + " face ids");
      for (std::size_t i = 0; i < tris.size(); ++i) {
        const std::uint32_t id = p.face_ids(static_cast<int>(i));
        if (id >= faces_.size()) faces_.resize(id + 1, wire::Tri{kNone, kNone, kNone});
        if (faces_[id][0] == kNone) ++num_faces_;
        faces_[id] = tris[i];
      }
    } else if (p.face_ids_size() > 0) {
      throw ReplicaError("face ids without faces");
    }
    if (!p.moved_draco().empty()) {
      const wire::Geometry g = wire::decode(p.moved_draco(), true);
      if (g.positions.size() != p.num_moved())
        throw ReplicaError("moved point count disagrees");
      for (std::size_t i = 0; i < g.positions.size(); ++i) {
        if (!has_vertex(g.ids[i]))
          throw ReplicaError("moved vertex " + std::to_string(g.ids[i]) + " is unknown");
        pos_[g.ids[i]] = g.positions[i];
      }
    }
  } catch (const wire::CodecError& e) {
    throw ReplicaError(std::string("frame ") + std::to_string(frame.frame_number()) + ": " +
                       e.what());
  }
  if (num_vertices_ != frame.num_vertices() || num_faces_ != frame.num_faces())
    throw ReplicaError("after frame " + std::to_string(frame.frame_number()) + ": " +
                       std::to_string(num_vertices_) + " vertices / " +
                       std::to_string(num_faces_) + " faces, the server says " +
                       std::to_string(frame.num_vertices()) + " / " +
                       std::to_string(frame.num_faces()));
  last_ = frame;
  last_.clear_patch();
}

Mesh Replica::to_mesh() const {
  Mesh m;
  std::vector<VertexHandle> handle(has_.size());
  for (std::size_t v = 0; v < has_.size(); ++v)
    if (has_[v]) handle[v] = m.add_vertex(Vec3(pos_[v][0], pos_[v][1], pos_[v][2]));
  for (const auto& f : faces_)
    if (f[0] != kNone) m.add_face(handle[f[0]], handle[f[1]], handle[f[2]]);
  return m;
}

}  // namespace dynremesh::client
