#include "server/session_checkpoint.h"

#include <string>

#include "core/sizing_field.h"
#include "server/engine_params.h"

namespace dynremesh::service {

namespace {

std::array<std::int32_t, 3> corners_of(const Mesh& m, FaceHandle f,
                                       const std::vector<std::int32_t>& index) {
  std::array<std::int32_t, 3> out{};
  int k = 0;
  for (auto v : m.fv_range(f)) out[k++] = index[v.idx()];
  return out;
}

// D with the given corner order per face: Domain reads a face's corners from its halfedge
// onwards, and the link's barycentrics refer to that order, so each face's halfedge is set to
// the one leaving its first corner.
Mesh domain_mesh(const CheckpointData& c) {
  Mesh d;
  for (const auto& p : c.domain_points) d.add_vertex(p);
  for (std::size_t i = 0; i < c.domain_faces.size(); ++i) {
    const auto& f = c.domain_faces[i];
    const FaceHandle fh = d.add_face(VertexHandle(f[0]), VertexHandle(f[1]), VertexHandle(f[2]));
    if (!fh.is_valid())
      throw CheckpointError("domain face " + std::to_string(i) + " cannot be added");
    for (auto h : d.fh_range(fh))
      if (d.from_vertex_handle(h).idx() == f[0]) d.set_halfedge_handle(fh, h);
  }
  return d;
}

Mesh remesh_mesh(const CheckpointData& c) {
  Mesh m;
  for (std::size_t i = 0; i < c.link.size(); ++i) m.add_vertex(Vec3(0, 0, 0));
  for (std::size_t i = 0; i < c.faces.size(); ++i) {
    const auto& f = c.faces[i];
    if (!m.add_face(VertexHandle(f[0]), VertexHandle(f[1]), VertexHandle(f[2])).is_valid())
      throw CheckpointError("mesh face " + std::to_string(i) + " cannot be added");
  }
  return m;
}

}  // namespace

CheckpointData checkpoint_of(Session& s) {
  CheckpointData c;
  std::lock_guard elock(s.engine_m);
  const Remesher& e = *s.engine;
  const Domain& d = e.domain();
  c.domain_points.reserve(d.mesh().n_vertices());
  for (std::size_t v = 0; v < d.mesh().n_vertices(); ++v)
    c.domain_points.push_back(d.point(static_cast<int>(v)));
  c.domain_faces.reserve(d.num_faces());
  for (int f = 0; f < d.num_faces(); ++f) {
    const auto& k = d.corners(f);
    c.domain_faces.push_back({k[0], k[1], k[2]});
  }
  const Mesh& m = e.mesh();
  std::vector<std::int32_t> index(m.n_vertices(), -1);
  for (auto v : m.vertices()) {
    index[v.idx()] = static_cast<std::int32_t>(c.link.size());
    c.link.push_back(e.link(v));
  }
  for (auto f : m.faces()) c.faces.push_back(corners_of(m, f, index));
  const RemeshParams& p = e.params();
  c.targets = p.targets;
  c.lambda = p.lambda;
  c.weights = static_cast<std::int32_t>(p.weights);
  c.max_step_halvings = p.max_step_halvings;
  c.local_param = p.local_param;
  c.sliver_angle = p.sliver_angle;
  c.convergence_tolerance = p.convergence_tolerance;
  c.iteration = s.iteration();
  c.applied_seq = s.engine_seq;
  c.skeleton = e.domain_skeleton().feature_spec();
  if (p.sizing) c.sizing = p.sizing->values();
  c.region = p.region;
  c.snap_pending = s.snap_pending;
  c.active_set = p.active_set.enabled;
  c.region_map = static_cast<std::uint8_t>(s.region_map);
  if (s.handle_cache) {
    const HandleCache& h = *s.handle_cache;
    CheckpointHandle ch;
    ch.roi.assign(h.region.roi.begin(), h.region.roi.end());
    ch.handle.assign(h.region.handle.begin(), h.region.handle.end());
    ch.energy = static_cast<std::int32_t>(h.options.energy);
    ch.weights = static_cast<std::int32_t>(h.options.weights);
    for (int v : h.region.roi) ch.rest.push_back(h.rest[v]);
    c.handle = std::move(ch);
  }

  std::lock_guard lock(s.m);
  c.session_id = s.id;
  c.token = s.token;
  c.state = static_cast<std::uint32_t>(s.state);
  c.cap = s.cap;
  c.budget = s.budget;
  c.pending_steps = s.pending_steps;
  c.run_to_cap = s.run_to_cap;
  c.last_seq = s.last_seq;
  c.last_response = s.last_response.SerializeAsString();
  c.pending_targets = s.pending_targets;
  for (const PendingEdit& pe : s.pending_edits)
    c.pending_edits.push_back({pe.seq, static_cast<std::uint32_t>(pe.kind), pe.request});
  c.mean_edge = s.mean_edge;
  c.area = s.area;
  c.quant = s.quant;
  return c;
}

std::shared_ptr<Session> session_from(const CheckpointData& c) {
  auto s = std::make_shared<Session>();
  RemeshParams p;
  p.targets = c.targets;
  p.lambda = c.lambda;
  p.weights = static_cast<RelaxationWeights>(c.weights);
  p.max_step_halvings = c.max_step_halvings;
  p.local_param = c.local_param;
  p.sliver_angle = c.sliver_angle;
  p.convergence_tolerance = c.convergence_tolerance;
  p.skeleton = c.skeleton;
  if (!c.sizing.empty()) p.sizing = std::make_shared<SizingField>(c.sizing);
  p.region = c.region;
  p.active_set = session_active_set(c.active_set);
  p.threads = 0;  // as new sessions (ServiceOptions::relax_in_classes is off by default)
  p.relax_parts = kSessionRelaxParts;
  Mesh dm = domain_mesh(c);
  s->topology = std::make_shared<const Mesh>(dm);
  s->engine = std::make_unique<Remesher>(std::move(dm), remesh_mesh(c), c.link, p);
  s->engine->reset_focus();  // as a new session with this region
  if (!v1::RegionMapMode_IsValid(c.region_map))
    throw CheckpointError("region map mode " + std::to_string(c.region_map) + " is unknown");
  s->region_map = static_cast<v1::RegionMapMode>(c.region_map);
  apply_region_map(*s->engine, s->region_map);
  const Domain& d = s->engine->domain();
  for (int f = 0; f < d.num_faces(); ++f) {
    const auto& k = d.corners(f);
    const auto& want = c.domain_faces[f];
    if (k[0] != want[0] || k[1] != want[1] || k[2] != want[2])
      throw CheckpointError("domain face " + std::to_string(f) + " changed its corner order");
  }
  s->id = c.session_id;
  s->token = c.token;
  s->quant = c.quant;
  s->cap = c.cap;
  s->budget = c.budget;
  s->mean_edge = c.mean_edge;
  s->area = c.area;
  s->iteration_base = c.iteration;
  s->engine_seq = c.applied_seq;
  s->state = static_cast<v1::SessionState>(c.state);
  s->pending_steps = c.pending_steps;
  s->run_to_cap = c.run_to_cap;
  s->last_seq = c.last_seq;
  s->seq_to_apply = c.last_seq;
  if (!s->last_response.ParseFromString(c.last_response))
    throw CheckpointError("the last edit response does not parse");
  s->pending_targets = c.pending_targets;
  s->snap_pending = c.snap_pending;
  for (const auto& e : c.pending_edits)
    s->pending_edits.push_back({e.seq, static_cast<PendingEdit::Kind>(e.kind), e.request});
  if (c.handle) {
    // The rest pose: D now, with the roi back where the handle edit started; the system is
    // factored again on the next transform.
    HandleCache h;
    h.region.roi.assign(c.handle->roi.begin(), c.handle->roi.end());
    h.region.handle.assign(c.handle->handle.begin(), c.handle->handle.end());
    h.options.energy = static_cast<FairingEnergy>(c.handle->energy);
    h.options.weights = static_cast<FairingWeights>(c.handle->weights);
    h.rest = c.domain_points;
    for (std::size_t i = 0; i < h.region.roi.size(); ++i)
      h.rest[h.region.roi[i]] = c.handle->rest[i];
    s->handle_cache = std::move(h);
  }
  return s;
}

}  // namespace dynremesh::service
