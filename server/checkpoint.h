#pragma once
// Session checkpoints: everything a restarted server needs to continue a session — D, M with its
// link (a D face and barycentrics per M vertex), the engine parameters, the iteration, the edit
// sequence numbers, the session's state, id and token.
//
// File format (version 3, little-endian, one file per session named <session id>.ckpt):
//   "DRMCKPT1" (8 bytes) | u32 version | u64 payload bytes | u64 FNV-1a hash of the payload |
//   payload (the fields of CheckpointData in declaration order; strings and arrays are a u64
//   count followed by the elements). Version 1 files (without the fields marked "version 2")
//   are still read: they restore with only D's boundary as the skeleton and no sizing or region,
//   which is what every version 1 session had; version 2 files (without "version 3") restore
//   with active-set iterations off, as every version 2 session ran.
// Files are written to a temporary name, flushed and renamed, so a reader sees either the old or
// the new checkpoint, never half of one. read_checkpoint() checks the magic, the version, the
// sizes (before anything is allocated), the hash and every index, and throws CheckpointError.
#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "codec/codec.h"
#include "core/link.h"
#include "core/remesh_params.h"

namespace dynremesh::service {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kCheckpointVersion = 4;

// An accepted structural edit the engine had not applied yet (server/session.h PendingEdit).
struct CheckpointEdit {
  std::uint64_t seq = 0;
  std::uint32_t kind = 0;
  std::string request;
};

// The rest pose of the cached handle edit (server/session.h HandleCache): only the roi's
// positions are kept, the other vertices have not moved since.
struct CheckpointHandle {
  std::vector<std::int32_t> roi, handle;
  std::int32_t energy = 0, weights = 0;
  std::vector<Vec3> rest;  // per roi entry
};

struct CheckpointData {
  std::string session_id, token;
  // Session bookkeeping.
  std::uint32_t state = 0;  // v1::SessionState
  std::uint32_t cap = 0, iteration = 0, pending_steps = 0;
  std::uint32_t budget = 0;  // version 4; older checkpoints: the cap
  bool run_to_cap = false;
  std::uint64_t last_seq = 0;     // last accepted edit
  std::uint64_t applied_seq = 0;  // last edit the engine had applied
  std::string last_response;      // serialized v1::EditResponse of last_seq (for retries)
  double mean_edge = 0, area = 0;
  wire::Quantization quant;
  // Engine parameters (the density hook is not stored: the service never sets it).
  EdgeTargets targets;
  std::optional<EdgeTargets> pending_targets;
  double lambda = 1, sliver_angle = 30, convergence_tolerance = 2e-3;
  std::int32_t weights = 0, max_step_halvings = 5;
  LocalParamOptions local_param;
  // D, with faces as Domain::corners (the order the barycentrics refer to).
  std::vector<Vec3> domain_points;
  std::vector<std::array<std::int32_t, 3>> domain_faces;
  // M, compact: faces as vertex indices, one link point per vertex.
  std::vector<std::array<std::int32_t, 3>> faces;
  std::vector<LinkPoint> link;
  // Version 2: the skeleton (D's bone edges but the boundary, user corners), the sizing field
  // (empty: none), the region, whether FEATURES_MODE_SNAP has yet to snap, the structural edits
  // not applied yet, and the handle edit's rest pose. D above is the edited D.
  SkeletonSpec skeleton;
  std::vector<double> sizing;
  RegionSpec region;
  bool snap_pending = false;
  std::vector<CheckpointEdit> pending_edits;
  std::optional<CheckpointHandle> handle;
  // Version 3: whether the session runs active-set iterations (RemeshParams::active_set).
  bool active_set = false;
  // Version 4: SessionParams.region_map (0 before).
  std::uint8_t region_map = 0;
};

std::string encode_checkpoint(const CheckpointData& c);
// Throws CheckpointError naming what is wrong.
CheckpointData decode_checkpoint(std::string_view bytes);

// Reads and decodes a file; throws CheckpointError (with the path) on any problem.
CheckpointData read_checkpoint(const std::string& path);
// Writes `bytes` to `path` atomically (temporary file in the same folder, fsync, rename).
// Throws std::runtime_error with the path and errno text.
void write_file_atomically(const std::string& path, const std::string& bytes);

}  // namespace dynremesh::service
