#pragma once
// One remeshing session of the service: the engine, the edit bookkeeping, the published picture
// subscribers follow, and the checkpoint bookkeeping. Shared by the service (service.cpp) and the
// checkpoint conversion (session_checkpoint.cpp).
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "codec/codec.h"
#include "core/fairing.h"
#include "core/remesher.h"
#include "dynremesh/v1/remesh.pb.h"
#include "server/delta.h"
#include "server/frame_quality.h"
#include "server/session_distance.h"
#include "server/session_picture.h"

namespace dynremesh::service {

using Clock = std::chrono::steady_clock;

struct Published {
  std::uint64_t version = 0;
  std::shared_ptr<const MeshState> mesh;
  v1::Frame header;  // every field but kind, frame_number, quantization and patch
};

class Subscriber;

// An accepted structural edit waiting for the engine (EditSkeleton, SetRegion, TransformHandle):
// the validated request, serialized, so that a checkpoint can keep it as it is.
struct PendingEdit {
  enum Kind : std::uint32_t { Skeleton = 1, Region = 2, Handle = 3 };
  std::uint64_t seq = 0;
  Kind kind = Skeleton;
  std::string request;  // the serialized v1 request message
};

// The factored fairing system of the last TransformHandle (thesis 4.4.1), reused while roi,
// handle and energy stay the same. Transforms are relative to `rest`, D's positions when this
// roi + handle were first used.
struct HandleCache {
  EditRegion region;
  FairingOptions options;
  std::vector<Vec3> rest;              // every D vertex (outside the roi: unchanged since)
  std::unique_ptr<FreeformEdit> edit;  // built on first use (null after a restore)
  bool same(const EditRegion& r, const FairingOptions& o) const {
    return r.roi == region.roi && r.handle == region.handle && o.energy == options.energy &&
           o.weights == options.weights;
  }
};

class Session {
 public:
  std::string id, token;
  wire::Quantization quant;
  // The iteration cap, and the budget an accepted edit of the targets or of the shape grants from
  // the iteration it arrives at (CreateSession's `iterations`): the cap bounds the work a request
  // causes, and a slider moved after the cap was reached must still remesh.
  std::uint32_t cap = 0, budget = 0;
  double mean_edge = 0, area = 0;

  // D's connectivity (and input positions) for validating edits on gRPC threads; never changes.
  std::shared_ptr<const Mesh> topology;

  std::mutex engine_m;  // held while the engine is used; taken before `m`
  std::unique_ptr<Remesher> engine;
  // FEATURES_MODE_SNAP: snap once the session reaches kSnapAfterIterations (guarded by engine_m).
  bool snap_pending = false;
  // SessionParams.region_map, for checkpoints (the engine keeps applying it on set_region).
  v1::RegionMapMode region_map = v1::REGION_MAP_MODE_UNSPECIFIED;
  std::optional<HandleCache> handle_cache;  // guarded by engine_m
  SessionDistance distance;                 // the frames' distance figure; guarded by engine_m
  // A restored engine counts iterations from 0; the session's iteration is base + engine's.
  std::uint32_t iteration_base = 0;
  std::uint64_t engine_seq = 0;  // last edit the engine has applied (guarded by engine_m)
  FrameQuality frame_quality;    // the frames' quality figures (guarded by engine_m)
  SessionPicture picture;        // the frames' picture of M (guarded by engine_m)
  // M changed outside a step: the next frame measures and captures it whole (engine_m held).
  void changed_outside_step() {
    frame_quality.invalidate();
    picture.invalidate();
  }
  std::uint32_t iteration() const {
    return iteration_base + static_cast<std::uint32_t>(engine->iteration());
  }

  std::mutex m;  // guards everything below
  v1::SessionState state = v1::SESSION_STATE_PAUSED;
  std::uint32_t pending_steps = 0;
  bool run_to_cap = false;
  std::uint64_t last_seq = 0;  // last accepted edit
  v1::EditResponse last_response;
  std::uint64_t seq_to_apply = 0;  // last accepted edit not yet seen by the engine
  std::optional<EdgeTargets> pending_targets;
  std::deque<PendingEdit> pending_edits;  // in seq order
  bool scheduled = false;                 // a worker task is queued or running
  bool closed = false;
  std::shared_ptr<const Published> published;
  std::vector<std::weak_ptr<Subscriber>> subscribers;
  Clock::time_point last_activity = Clock::now();
  // Accepted edits whose first frame has not been sent yet (for the latency histogram).
  std::deque<std::pair<std::uint64_t, Clock::time_point>> edit_arrivals;
  // Checkpointing: iterations since the last checkpoint, and whether anything changed since.
  std::uint32_t iterations_since_checkpoint = 0;
  bool dirty = false;

  // Serializes checkpoint writes and the deletion at close (a write never resurrects a file).
  std::mutex checkpoint_m;
  bool checkpoint_deleted = false;  // guarded by checkpoint_m
  // Captures taken and the latest one written (RemeshService::capture_checkpoint), guarded by
  // checkpoint_m.
  std::uint64_t checkpoint_captured = 0, checkpoint_stored = 0;

  // The state after a round that may have run an iteration (m held): RUNNING ends at the cap,
  // at convergence when running to the cap, or after the steps asked for. `applied_seq` is the
  // last edit the round handed the engine. A session that converged while later edits wait stays
  // RUNNING: new targets undo the convergence, and a FINISHED session would leave them unrun until
  // the client resumed it, although its SetTargets was answered RUNNING (the browser test's
  // slider move that never changed the face count).
  void settle_round_locked(std::uint32_t iteration, bool converged, std::uint64_t applied_seq) {
    if (state != v1::SESSION_STATE_RUNNING) return;
    const bool edits_waiting =
        seq_to_apply != applied_seq || pending_targets.has_value() || !pending_edits.empty();
    if (iteration >= cap)
      state = v1::SESSION_STATE_FINISHED;
    else if (run_to_cap && converged && pending_steps == 0 && !edits_waiting)
      state = v1::SESSION_STATE_FINISHED;
    else if (!run_to_cap && pending_steps == 0)
      state = v1::SESSION_STATE_PAUSED;
  }

  // An accepted edit of the targets or the shape at `iteration` (m held): the cap grows to give it
  // the session's budget of iterations.
  void grant_budget_locked(std::uint32_t iteration) {
    const std::uint64_t wanted = std::uint64_t{iteration} + budget;
    cap = static_cast<std::uint32_t>(
        std::max<std::uint64_t>(cap, std::min<std::uint64_t>(wanted, UINT32_MAX)));
  }

  std::shared_ptr<const Published> current() {
    std::lock_guard lock(m);
    return published;
  }
  // Publishes a new version: the previous header changed by `edit`, and `mesh` if given.
  template <class F>
  void publish_locked(F&& edit, std::shared_ptr<const MeshState> mesh = nullptr) {
    auto p = std::make_shared<Published>();
    if (published) *p = *published;
    p->version = published ? published->version + 1 : 1;
    if (mesh) p->mesh = std::move(mesh);
    edit(p->header);
    published = std::move(p);
  }
  void notify();
  bool has_live_subscribers();
};

}  // namespace dynremesh::service
