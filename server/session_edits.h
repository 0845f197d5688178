#pragma once
// Structural edits of a session's engine (EditSkeleton, SetRegion, TransformHandle), applied
// between iterations on a worker with the session's engine_m held. Requests were validated on
// arrival (engine_params.h); what can still fail here (a fairing system that turns out
// numerically singular, a deformed D leaving the session's quantization box) is reported as a
// message and changes nothing.
#include <string>

#include "server/session.h"

namespace dynremesh::service {

// Applies one edit to s.engine. Returns an empty string on success, else why it was skipped.
// Sets *geometry_changed when M's positions changed (a new picture must be captured).
std::string apply_structural_edit(Session& s, const PendingEdit& e, bool* geometry_changed);

// Moves D's `vertices` to `points` (same connectivity) and lets M follow through its link
// (thesis 4.4.5, approach 1). Throws InputError (nothing changed) for a bad position.
void move_domain(Session& s, const std::vector<int>& vertices, const std::vector<Vec3>& points);

}  // namespace dynremesh::service
