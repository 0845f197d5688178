#pragma once
// The elements a pass of a restricted step (RemeshContext::active set: the active set or the
// focus) must visit, so that it need not walk all of M testing is_active first.
//
// An edge is worked on only while both its endpoints are active (vertices made during the step
// count as active), a face only while its three corners are. Such an edge or face is always
// incident to an active vertex, and it stays so when the step's operations rewire it: a flip
// turns an active edge into another (its id was incident to an active vertex), a collapse moves
// the edges and faces of an active vertex onto another active vertex, a split makes its new
// elements around a new (active) vertex. So the ids incident to the active vertices at the start
// of a pass hold every element the pass could work on; visited in increasing id order with the
// same tests, the pass does exactly what the full walk does, bit for bit.
#include <cstddef>
#include <vector>

#include "core/remesh_context.h"

namespace dynremesh {

// The ids i with marked[i] set, ascending (a scan of eight bytes at a time: far cheaper than
// sorting the incident ids, and cheaper than the per-element tests of a full walk).
std::vector<int> marked_ids(const std::vector<char>& marked);

// Vertex ids below `end` the pass visits, ascending: every id when ctx.active is null (no
// restriction, or RemeshParams::walk_all_elements), otherwise the active ones (ids beyond
// ctx.active's size are new, hence active).
std::vector<int> pass_vertices(const RemeshContext& ctx, std::size_t end);
// Edge ids below `end`, ascending: every id without a restriction, otherwise those of the edges
// incident to an active vertex (live or not: the pass tests that itself).
std::vector<int> pass_edges(const RemeshContext& ctx, std::size_t end);
// Face ids below `end`, ascending, likewise.
std::vector<int> pass_faces(const RemeshContext& ctx, std::size_t end);

}  // namespace dynremesh
