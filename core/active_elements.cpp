#include "core/active_elements.h"

#include <numeric>

namespace dynremesh {

namespace {
std::vector<int> all_ids(std::size_t end) {
  std::vector<int> ids(end);
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

// The marked ids below marked.size(), ascending (a byte scan: far cheaper than sorting the
// incident ids, and cheaper than the per-element tests of a full walk).
std::vector<int> marked_ids(const std::vector<char>& marked) {
  std::vector<int> ids;
  for (std::size_t i = 0; i < marked.size(); ++i)
    if (marked[i]) ids.push_back(static_cast<int>(i));
  return ids;
}

// Marks, per id below `end`, the elements `around(v, mark)` reaches from every live active
// vertex.
template <class Around>
std::vector<int> incident_ids(const RemeshContext& ctx, std::size_t end, Around around) {
  std::vector<char> marked(end, 0);
  for (int v : pass_vertices(ctx, ctx.mesh.n_vertices())) {
    const VertexHandle vh(v);
    if (!ctx.mesh.status(vh).deleted()) around(vh, marked);
  }
  return marked_ids(marked);
}
}  // namespace

std::vector<int> pass_vertices(const RemeshContext& ctx, std::size_t end) {
  if (!ctx.active || ctx.params.walk_all_elements) return all_ids(end);
  const std::vector<char>& active = *ctx.active;
  std::vector<int> ids;
  for (std::size_t i = 0; i < end; ++i)
    if (i >= active.size() || active[i]) ids.push_back(static_cast<int>(i));
  return ids;
}

std::vector<int> pass_edges(const RemeshContext& ctx, std::size_t end) {
  if (!ctx.active || ctx.params.walk_all_elements) return all_ids(end);
  return incident_ids(ctx, end, [&](VertexHandle v, std::vector<char>& marked) {
    for (auto e : ctx.mesh.ve_range(v))
      if (static_cast<std::size_t>(e.idx()) < marked.size()) marked[e.idx()] = 1;
  });
}

std::vector<int> pass_faces(const RemeshContext& ctx, std::size_t end) {
  if (!ctx.active || ctx.params.walk_all_elements) return all_ids(end);
  return incident_ids(ctx, end, [&](VertexHandle v, std::vector<char>& marked) {
    for (auto f : ctx.mesh.vf_range(v))
      if (static_cast<std::size_t>(f.idx()) < marked.size()) marked[f.idx()] = 1;
  });
}

}  // namespace dynremesh
