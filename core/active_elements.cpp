#include "core/active_elements.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <numeric>

namespace dynremesh {

namespace {
std::vector<int> all_ids(std::size_t end) {
  std::vector<int> ids(end);
  std::iota(ids.begin(), ids.end(), 0);
  return ids;
}

// Appends the ids i below n with marked[i] set, ascending. A focused step's marks are sparse (a
// region's few hundred vertices of M's tens of thousands) and every pass scans them: eight bytes
// are tested at once and a zero word is skipped (byte by byte, the scans were a fifth of the
// instructions of a region's steps on bunny).
void append_marked(const char* marked, std::size_t n, std::vector<int>& ids) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, marked + i, sizeof word);
    if (word == 0) continue;
    for (std::size_t k = i; k < i + 8; ++k)
      if (marked[k]) ids.push_back(static_cast<int>(k));
  }
  for (; i < n; ++i)
    if (marked[i]) ids.push_back(static_cast<int>(i));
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

std::vector<int> marked_ids(const std::vector<char>& marked) {
  std::vector<int> ids;
  append_marked(marked.data(), marked.size(), ids);
  return ids;
}

std::vector<int> pass_vertices(const RemeshContext& ctx, std::size_t end) {
  if (!ctx.active || ctx.params.walk_all_elements) return all_ids(end);
  const std::vector<char>& active = *ctx.active;
  std::vector<int> ids;
  append_marked(active.data(), std::min(end, active.size()), ids);
  for (std::size_t i = active.size(); i < end; ++i) ids.push_back(static_cast<int>(i));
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
