#include "server/delta.h"

#include <algorithm>

namespace dynremesh::service {

wire::Quantization quantization_for(const Mesh& mesh) {
  std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (auto v : mesh.vertices())
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], mesh.point(v)[k]);
      hi[k] = std::max(hi[k], mesh.point(v)[k]);
    }
  return wire::Quantization::for_box(lo, hi);
}

namespace {
FaceCorners face_corners(const Mesh& mesh, FaceHandle f) {
  wire::Tri t{};
  int k = 0;
  for (auto v : mesh.fv_range(f)) {
    if (k < 3) t[k] = static_cast<std::uint32_t>(v.idx());
    ++k;
  }
  if (k != 3) return {kNoFace, kNoFace, kNoFace};  // not a triangle: cannot happen in a TriMesh
  const wire::Tri c = wire::canonical(t);
  return {static_cast<std::int32_t>(c[0]), static_cast<std::int32_t>(c[1]),
          static_cast<std::int32_t>(c[2])};
}

void capture_skeleton(const Mesh& mesh, const Skeleton& skeleton, MeshState& s) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bones;
  for (auto e : mesh.edges()) {
    if (!skeleton.is_bone(e)) continue;
    const auto h = mesh.halfedge_handle(e, 0);
    const auto a = static_cast<std::uint32_t>(mesh.from_vertex_handle(h).idx());
    const auto b = static_cast<std::uint32_t>(mesh.to_vertex_handle(h).idx());
    bones.emplace_back(std::min(a, b), std::max(a, b));
  }
  std::sort(bones.begin(), bones.end());
  for (const auto& [a, b] : bones) s.bones.insert(s.bones.end(), {a, b});
  for (auto v : mesh.vertices())
    if (skeleton.role(v) == SkeletonRole::Corner)
      s.corners.push_back(static_cast<std::uint32_t>(v.idx()));
}

// The skeleton goes whole, and only when it differs from the subscriber's (it changes rarely:
// on skeleton edits, and when a split or collapse touches a bone).
bool patch_skeleton(const MeshState& now, SubscriberView& view, v1::MeshPatch* patch) {
  if (view.has_skeleton && view.bones == now.bones && view.corners == now.corners) return false;
  auto* sk = patch->mutable_skeleton();
  sk->mutable_bone_edges()->Add(now.bones.begin(), now.bones.end());
  sk->mutable_corners()->Add(now.corners.begin(), now.corners.end());
  view.bones = now.bones;
  view.corners = now.corners;
  view.has_skeleton = true;
  return true;
}
}  // namespace

MeshState capture(const Mesh& mesh, const wire::Quantization& quant, const Skeleton* skeleton) {
  MeshState s;
  if (skeleton) capture_skeleton(mesh, *skeleton, s);
  s.q.resize(mesh.n_vertices());
  s.alive.assign(mesh.n_vertices(), 0);
  s.faces.assign(mesh.n_faces(), FaceCorners{kNoFace, kNoFace, kNoFace});
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    s.q[v.idx()] = quant.quantize(p[0], p[1], p[2]);
    s.alive[v.idx()] = 1;
    ++s.num_vertices;
  }
  for (auto f : mesh.faces()) {
    s.faces[f.idx()] = face_corners(mesh, f);
    s.num_faces += s.faces[f.idx()][0] != kNoFace;
  }
  return s;
}

namespace {
using IdPair = std::pair<std::uint32_t, std::uint32_t>;

// The vertex pairs (sorted within) of a face's three edges, and its corners.
void add_triangle(const FaceCorners& c, std::vector<IdPair>& pairs,
                  std::vector<std::uint32_t>& vertices) {
  if (c[0] == kNoFace) return;
  for (int k = 0; k < 3; ++k) {
    const auto a = static_cast<std::uint32_t>(c[k]), b = static_cast<std::uint32_t>(c[(k + 1) % 3]);
    pairs.emplace_back(std::min(a, b), std::max(a, b));
    vertices.push_back(a);
  }
}

template <class T>
void sort_unique(std::vector<T>& v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// A step changes bone edges and roles only where it changed connectivity: an edge that appears,
// vanishes, or changes its bone flag (a split or collapse along a bone) is an edge of a face the
// step added, changed or removed, and a vertex changes its role only as a corner of such a face
// or when it is new (skeleton.cpp). So the skeleton's picture is the old one with those pairs and
// vertices looked up again.
void update_skeleton(MeshState& s, const Mesh& mesh, const Skeleton& skeleton,
                     std::vector<IdPair> pairs, std::vector<std::uint32_t> vertices) {
  sort_unique(pairs);
  sort_unique(vertices);
  std::vector<IdPair> bones;
  for (std::size_t i = 0; i + 1 < s.bones.size(); i += 2) {
    const IdPair p(s.bones[i], s.bones[i + 1]);
    if (!std::binary_search(pairs.begin(), pairs.end(), p)) bones.push_back(p);
  }
  for (const IdPair& p : pairs) {
    const VertexHandle a(static_cast<int>(p.first)), b(static_cast<int>(p.second));
    if (mesh.status(a).deleted() || mesh.status(b).deleted()) continue;
    const auto h = mesh.find_halfedge(a, b);
    if (h.is_valid() && skeleton.is_bone(mesh.edge_handle(h))) bones.push_back(p);
  }
  std::sort(bones.begin(), bones.end());
  s.bones.clear();
  for (const auto& [a, b] : bones) s.bones.insert(s.bones.end(), {a, b});
  std::vector<std::uint32_t> corners;
  for (std::uint32_t c : s.corners)
    if (!std::binary_search(vertices.begin(), vertices.end(), c)) corners.push_back(c);
  for (std::uint32_t v : vertices) {
    const VertexHandle vh(static_cast<int>(v));
    if (!mesh.status(vh).deleted() && skeleton.role(vh) == SkeletonRole::Corner)
      corners.push_back(v);
  }
  std::sort(corners.begin(), corners.end());
  s.corners = std::move(corners);
}
}  // namespace

void update_capture(MeshState& s, const Mesh& mesh, const wire::Quantization& quant,
                    const ChangeSet& step, const Skeleton* skeleton) {
  std::vector<IdPair> pairs;
  std::vector<std::uint32_t> vertices;
  s.q.resize(mesh.n_vertices());
  s.alive.resize(mesh.n_vertices(), 0);
  s.faces.resize(mesh.n_faces(), FaceCorners{kNoFace, kNoFace, kNoFace});
  auto set_face = [&](int f, const FaceCorners& c) {
    add_triangle(s.faces[f], pairs, vertices);  // the old triangle
    add_triangle(c, pairs, vertices);           // the new one
    s.num_faces += (c[0] != kNoFace) - (s.faces[f][0] != kNoFace);
    s.faces[f] = c;
  };
  for (int f : step.faces_removed) set_face(f, {kNoFace, kNoFace, kNoFace});
  for (int f : step.faces_added) {
    const FaceHandle fh(f);
    set_face(f, mesh.status(fh).deleted() ? FaceCorners{kNoFace, kNoFace, kNoFace}
                                          : face_corners(mesh, fh));
  }
  auto set_vertex = [&](int v) {
    const VertexHandle vh(v);
    const bool live = !mesh.status(vh).deleted();
    s.num_vertices += live - (s.alive[v] != 0);
    s.alive[v] = live;
    if (live) {
      const auto& p = mesh.point(vh);
      s.q[v] = quant.quantize(p[0], p[1], p[2]);
    }
  };
  for (int v : step.vertices_removed) set_vertex(v), vertices.push_back(std::uint32_t(v));
  for (int v : step.vertices_added) set_vertex(v), vertices.push_back(std::uint32_t(v));
  for (int v : step.vertices_moved) set_vertex(v);
  if (skeleton) update_skeleton(s, mesh, *skeleton, std::move(pairs), std::move(vertices));
}

PatchStats make_patch(const MeshState& now, SubscriberView& view, const wire::Quantization& quant,
                      v1::MeshPatch* patch) {
  PatchStats st;
  const std::size_t nv = now.alive.size(), nf = now.faces.size();
  if (view.has.size() < nv) {
    view.has.resize(nv, 0);
    view.q.resize(nv);
  }
  if (view.faces.size() < nf) view.faces.resize(nf, FaceCorners{kNoFace, kNoFace, kNoFace});

  // Faces: removed, and upserted (new or corners changed).
  std::vector<std::uint32_t> upserts;
  for (std::size_t f = 0; f < view.faces.size(); ++f) {
    const bool had = view.faces[f][0] != kNoFace;
    const bool live = f < nf && now.faces[f][0] != kNoFace;
    if (had && !live) {
      patch->add_removed_face_ids(static_cast<std::uint32_t>(f));
      view.faces[f][0] = kNoFace;
      ++st.faces_removed;
    } else if (live && view.faces[f] != now.faces[f]) {
      upserts.push_back(static_cast<std::uint32_t>(f));
    }
  }
  // Vertices: removed.
  for (std::size_t v = 0; v < view.has.size(); ++v) {
    if (view.has[v] && !(v < nv && now.alive[v])) {
      patch->add_removed_vertex_ids(static_cast<std::uint32_t>(v));
      view.has[v] = 0;
      ++st.vertices_removed;
    }
  }

  // The upserted faces with all their vertices, in canonical order.
  std::sort(upserts.begin(), upserts.end(),
            [&](std::uint32_t a, std::uint32_t b) { return now.faces[a] < now.faces[b]; });
  std::vector<std::int32_t> local(nv, -1);
  std::vector<std::uint8_t> in_mesh(nv, 0);
  if (!upserts.empty()) {
    wire::Geometry g;
    g.faces.reserve(upserts.size());
    std::int64_t prev_id = 0;
    for (std::uint32_t f : upserts) {
      wire::Tri t{};
      for (int k = 0; k < 3; ++k) {
        const auto v = static_cast<std::size_t>(now.faces[f][k]);
        if (local[v] < 0) {
          local[v] = static_cast<std::int32_t>(g.positions.size());
          g.positions.push_back(quant.dequantize(now.q[v]));
          g.ids.push_back(static_cast<std::uint32_t>(v));
          in_mesh[v] = 1;
          view.has[v] = 1;
          view.q[v] = now.q[v];
        }
        t[k] = static_cast<std::uint32_t>(local[v]);
      }
      g.faces.push_back(t);
      patch->add_face_id_deltas(static_cast<std::int32_t>(static_cast<std::int64_t>(f) - prev_id));
      prev_id = f;
      view.faces[f] = now.faces[f];
    }
    patch->set_faces_draco(wire::encode(g, quant));
    st.faces_upserted = upserts.size();
    st.vertices_sent = g.positions.size();
  }

  // Moved vertices: the subscriber has them, they are not in the patch mesh, and their quantized
  // position changed. Sent as displacements on the grid, ids ascending.
  std::vector<std::uint32_t> moved_ids;
  std::vector<wire::Displacement> moved;
  for (std::size_t v = 0; v < nv; ++v) {
    if (!now.alive[v] || in_mesh[v] || !view.has[v] || view.q[v] == now.q[v]) continue;
    moved_ids.push_back(static_cast<std::uint32_t>(v));
    moved.push_back(
        {now.q[v][0] - view.q[v][0], now.q[v][1] - view.q[v][1], now.q[v][2] - view.q[v][2]});
    view.q[v] = now.q[v];
  }
  if (!moved.empty()) {
    patch->set_moved_draco(wire::encode_displacements(moved_ids, moved));
    patch->set_num_moved(static_cast<std::uint32_t>(moved.size()));
    st.vertices_moved = moved.size();
  }
  st.skeleton_sent = patch_skeleton(now, view, patch);
  view.num_vertices = now.num_vertices;
  view.num_faces = now.num_faces;
  return st;
}

}  // namespace dynremesh::service
