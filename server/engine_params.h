#pragma once
// The service's messages turned into engine parameters (features, sizing, region) and edit
// arguments, validated against D. Every function returns INVALID_ARGUMENT naming the offending
// field and entry (e.g. "add.bone_edges[2]: (5, 9) is not an edge of D") and changes nothing
// then; none of them touches the engine, so they run on gRPC threads before an edit is accepted.
#include <grpcpp/support/status.h>

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "core/active_set.h"
#include "core/domain_skeleton.h"
#include "core/fairing.h"
#include "core/mesh.h"
#include "core/region.h"
#include "core/remesher.h"
#include "core/sizing_field.h"
#include "dynremesh/v1/remesh.pb.h"

namespace dynremesh::service {

// Iterations a FEATURES_MODE_SNAP session runs with only the boundary before snapping (as
// `dynremesh remesh --features snap`).
inline constexpr std::uint32_t kSnapAfterIterations = 3;

// Bone edges and corners in D vertex indices; `where` prefixes the messages ("add",
// "features.user").
grpc::Status to_skeleton_spec(const v1::SkeletonElements& in, const Mesh& d,
                              const std::string& where, SkeletonSpec* out);

// The skeleton of a new session (mode + user elements). For SNAP, only the user elements (the
// session snaps later; *snap is set).
grpc::Status to_features(const v1::Features& in, const Mesh& d, SkeletonSpec* out, bool* snap);

// A region of D; `out` stays empty for a Region without a shape.
grpc::Status to_region(const v1::Region& in, const Mesh& d, const std::string& where,
                       RegionSpec* out);

// The sizing field of a new session (null for SIZING_MODE_UNSPECIFIED). `target` is the global
// target when the request gave one (needed by UNIFORM), else null.
grpc::Status to_sizing(const v1::Sizing& in, const Mesh& d, const double* target,
                       std::shared_ptr<const SizingField>* out);

// The active-set parameters of a session (core/active_set.h) for SessionParams.active_set;
// `batch`: a SubmitJob (off unless asked for). INVALID_ARGUMENT for an unknown mode.
grpc::Status to_active_set(v1::ActiveSetMode mode, bool batch, ActiveSetParams* out);
// The service's active-set parameters, on or off (also for a restored checkpoint).
ActiveSetParams session_active_set(bool enabled);
// SessionParams.region_map checked (INVALID_ARGUMENT for an unknown mode).
grpc::Status check_region_map(v1::RegionMapMode mode);
// Installs the map a session's region relaxes in (Remesher::use_region_map with the mode's bound;
// nothing for local maps). Also for a restored checkpoint; later set_region calls follow it.
void apply_region_map(Remesher& engine, v1::RegionMapMode mode);
// The parts a session's relaxation sweep runs in (RemeshParams::relax_parts; also for a restored
// checkpoint; ServiceOptions::relax_parts for new sessions).
inline constexpr int kSessionRelaxParts = 2;

// A TransformHandle request: indices in range and unique, the handle inside the region, at
// least one free vertex, every connected part of the free vertices next to a held one (else the
// fairing system is singular), a finite affine matrix with an invertible 3x3 part.
grpc::Status to_handle_edit(const v1::TransformHandleRequest& in, const Mesh& d, EditRegion* region,
                            Eigen::Matrix4d* transform, FairingOptions* options);

}  // namespace dynremesh::service
