#include "server/session_edits.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "core/errors.h"
#include "server/engine_params.h"

namespace dynremesh::service {

namespace {

std::string apply_skeleton(Session& s, const std::string& bytes) {
  v1::EditSkeletonRequest r;
  if (!r.ParseFromString(bytes)) return "the request does not parse";
  const Mesh& d = *s.topology;
  SkeletonSpec add, remove;
  if (auto st = to_skeleton_spec(r.add(), d, "add", &add); !st.ok()) return st.error_message();
  if (auto st = to_skeleton_spec(r.remove(), d, "remove", &remove); !st.ok())
    return st.error_message();
  s.engine->edit_skeleton(add, remove);
  s.engine->reset_focus();  // a skeleton edit concerns all of M (or of its region)
  return {};
}

std::string apply_region(Session& s, const std::string& bytes) {
  v1::SetRegionRequest r;
  if (!r.ParseFromString(bytes)) return "the request does not parse";
  RegionSpec spec;
  if (auto st = to_region(r.region(), *s.topology, "region", &spec); !st.ok())
    return st.error_message();
  s.engine->set_region(spec);
  s.engine->reset_focus();  // the steps follow the region (all of M without one)
  return {};
}

bool inside_box(const wire::Quantization& q, const Vec3& p) {
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= q.origin[k] && p[k] <= q.origin[k] + q.range)) return false;
  return true;
}

// The fairing system for this roi + handle: the cached one, or a new one whose rest pose is the
// current D (after a restore, the checkpointed rest pose).
const FreeformEdit& handle_system(Session& s, const EditRegion& region,
                                  const FairingOptions& options) {
  auto& c = s.handle_cache;
  if (!c || !c->same(region, options)) {
    c.emplace();
    c->region = region;
    c->options = options;
    const Domain& d = s.engine->domain();
    for (int v = 0; v < static_cast<int>(d.mesh().n_vertices()); ++v) c->rest.push_back(d.point(v));
  }
  if (!c->edit) {
    Mesh rest = s.engine->domain().mesh();
    for (auto v : rest.vertices()) rest.set_point(v, c->rest[v.idx()]);
    const auto t0 = std::chrono::steady_clock::now();
    c->edit = std::make_unique<FreeformEdit>(rest, region, options);
    spdlog::debug(
        "session {}: fairing system for {} roi / {} handle vertices factored in {:.1f} ms", s.id,
        region.roi.size(), region.handle.size(),
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return *c->edit;
}

std::string apply_handle(Session& s, const std::string& bytes, bool* geometry_changed) {
  v1::TransformHandleRequest r;
  if (!r.ParseFromString(bytes)) return "the request does not parse";
  EditRegion region;
  Eigen::Matrix4d t;
  FairingOptions options;
  if (auto st = to_handle_edit(r, *s.topology, &region, &t, &options); !st.ok())
    return st.error_message();
  std::vector<Vec3> points;
  const auto t0 = std::chrono::steady_clock::now();
  auto t1 = t0;
  try {
    const FreeformEdit& system = handle_system(s, region, options);
    t1 = std::chrono::steady_clock::now();
    points = system.deform(t);
  } catch (const InputError& e) {
    s.handle_cache.reset();
    return e.what();
  }
  for (int v : region.roi)
    if (!inside_box(s.quant, points[v]))
      return "D vertex " + std::to_string(v) +
             " would leave the session's quantization box (the input's bounding box grown by 5 %)";
  // Only the roi moves (the rest is held by the fairing).
  std::vector<Vec3> moved;
  moved.reserve(region.roi.size());
  for (int v : region.roi) moved.push_back(points[v]);
  const auto t2 = std::chrono::steady_clock::now();
  move_domain(s, region.roi, moved);
  auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
  spdlog::debug(
      "session {}: handle edit, {} roi vertices: system {:.2f} ms, solve {:.2f} ms, D moved and M "
      "re-lifted {:.2f} ms",
      s.id, region.roi.size(), ms(t0, t1), ms(t1, t2), ms(t2, std::chrono::steady_clock::now()));
  *geometry_changed = true;
  return {};
}

}  // namespace

// Approach 1 of thesis 4.4.5, incremental: D's vertices move in place (Remesher::move_domain),
// M keeps its link and so follows D, and the engine's caches drop only what the moved faces
// invalidate. The engine then focuses its steps on the moved faces; a session still remeshing
// (not converged) goes on over all of M, a converged one re-adapts only around the edit.
void move_domain(Session& s, const std::vector<int>& vertices, const std::vector<Vec3>& points) {
  const bool was_converged = s.engine->converged();
  const auto report = s.engine->move_domain(vertices, points);
  s.distance.invalidate();  // D's tree for the distance figure is stale
  if (!was_converged) s.engine->reset_focus();
  spdlog::debug("session {}: D moved: {} vertices, {} faces; {} M vertices re-lifted", s.id,
                report.moved_vertices, report.changed_faces, report.changes.vertices_moved.size());
}

std::string apply_structural_edit(Session& s, const PendingEdit& e, bool* geometry_changed) {
  try {
    switch (e.kind) {
      case PendingEdit::Skeleton:
        return apply_skeleton(s, e.request);
      case PendingEdit::Region:
        return apply_region(s, e.request);
      case PendingEdit::Handle:
        return apply_handle(s, e.request, geometry_changed);
    }
    return "unknown edit kind";
  } catch (const std::exception& e2) {
    return e2.what();
  }
}

}  // namespace dynremesh::service
