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
  return {};
}

std::string apply_region(Session& s, const std::string& bytes) {
  v1::SetRegionRequest r;
  if (!r.ParseFromString(bytes)) return "the request does not parse";
  RegionSpec spec;
  if (auto st = to_region(r.region(), *s.topology, "region", &spec); !st.ok())
    return st.error_message();
  s.engine->set_region(spec);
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
  try {
    points = handle_system(s, region, options).deform(t);
  } catch (const InputError& e) {
    s.handle_cache.reset();
    return e.what();
  }
  for (std::size_t v = 0; v < points.size(); ++v)
    if (!inside_box(s.quant, points[v]))
      return "D vertex " + std::to_string(v) +
             " would leave the session's quantization box (the input's bounding box grown by 5 %)";
  move_domain(s, points);
  *geometry_changed = true;
  return {};
}

}  // namespace

// Approach 1 of thesis 4.4.5 with what the engine offers today: a new Remesher on the moved D,
// starting from the current M and its link. D's connectivity (and each face's corner order) is
// kept, so every link point stays valid and M follows D exactly; the engine's caches and the
// coverage are rebuilt, and M is renumbered compactly (stable ids change where M had deleted
// elements, which subscribers receive as a larger delta, still exact).
void move_domain(Session& s, const std::vector<Vec3>& points) {
  Mesh d = s.engine->domain().mesh();
  for (auto v : d.vertices()) d.set_point(v, points[v.idx()]);
  const Mesh& m = s.engine->mesh();
  std::vector<LinkPoint> link;
  link.reserve(m.n_vertices());
  for (auto v : m.vertices()) link.push_back(s.engine->link(v));
  auto next = std::make_unique<Remesher>(std::move(d), compact_copy(m), link, s.engine->params());
  s.iteration_base += static_cast<std::uint32_t>(s.engine->iteration());
  s.engine = std::move(next);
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
