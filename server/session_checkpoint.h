#pragma once
// Conversion between a live Session and its checkpoint (checkpoint.h holds the file format).
#include <memory>

#include "server/checkpoint.h"
#include "server/session.h"

namespace dynremesh::service {

// A consistent picture of `s`: takes s.engine_m, then s.m.
CheckpointData checkpoint_of(Session& s);

// A session with its engine restored from D, M and the link; the caller publishes its first
// state. Throws CheckpointError (or InputError from the engine) when the data does not fit.
std::shared_ptr<Session> session_from(const CheckpointData& c);

}  // namespace dynremesh::service
