#pragma once
// The modeling part and the remeshing part of an interactive edit, side by side (thesis 4.4.5,
// approach 1: "the remeshing and the modeling run independently of each other ... we just
// transmit the altered vertex positions from the modeling part to the remeshing part"). While
// the remesher moves D and steps for handle transform k, the modeling part already works out D's
// positions for transform k + 1 on a thread of its own. Nothing the remesher reads is written by
// the modeling part and vice versa, so the remeshes are those of running the two parts one after
// the other, bit for bit. With a core for each part a drag costs per update the slower of the two,
// not their sum; where the remesher's sweep already keeps every core busy (relax_parts on two
// cores) the gain is small (0.9-1.15x measured on the igea drag).
#include <Eigen/Core>
#include <functional>
#include <span>
#include <vector>

#include "core/edit_remesh.h"

namespace dynremesh {

// D's positions for a handle transform (MultiresEdit::edit, FreeformEdit::deform). Called on the
// pipeline's modeling thread, one call at a time, in transform order.
using EditPositions = std::function<std::vector<Vec3>(const Eigen::Matrix4d&)>;

// Called on the caller's thread after update k (0-based) was remeshed, before update k + 1 is.
using EditUpdated = std::function<void(std::size_t k, const EditRemesher::Update&)>;

// For each transform in order: its positions from `edit`, then remesher.update(positions, steps)
// (EditRemesher::update; steps < 0: the options' iterations). The edit of the next transform runs
// during the update. An exception from either part is rethrown here once both parts stopped.
void run_edit_pipeline(std::span<const Eigen::Matrix4d> transforms, const EditPositions& edit,
                       EditRemesher& remesher, int steps, const EditUpdated& on_update = {});

}  // namespace dynremesh
