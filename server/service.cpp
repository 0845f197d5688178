#include "server/service.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <random>
#include <sstream>

#include "codec/codec.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/polygon_soup.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/validation.h"
#include "server/delta.h"
#include "server/engine_params.h"
#include "server/session.h"
#include "server/session_checkpoint.h"
#include "server/session_edits.h"
#include "server/worker_pool.h"

namespace dynremesh::service {

using grpc::Status;
using grpc::StatusCode;

// ---------------------------------------------------------------------------------------------
// Attach streams

class AttachReactor;

class Subscriber : public std::enable_shared_from_this<Subscriber> {
 public:
  // Without `geometry` (WatchJob) frames carry no patch and the stream ends at a final state.
  Subscriber(std::shared_ptr<Session> s, RemeshService& svc, bool geometry)
      : session_(std::move(s)),
        svc_(svc),
        pool_(svc.frame_pool()),
        heartbeat_(svc.options().heartbeat_seconds),
        geometry_(geometry) {}

  void set_reactor(grpc::ServerWriteReactor<v1::Frame>* r) {
    std::lock_guard lock(m_);
    reactor_ = r;
  }
  bool live() {
    std::lock_guard lock(m_);
    return !finished_;
  }

  // Sends what is due, if nothing is in flight: a newer version, the end, or a heartbeat.
  void kick() {
    std::lock_guard lock(m_);
    if (finished_ || in_flight_ || scheduled_ || !reactor_) return;
    auto pub = session_->current();
    const bool newer = pub->version > sent_version_;
    const auto state = pub->header.state();
    const bool final_state =
        state == v1::SESSION_STATE_CLOSED ||
        (!geometry_ && (state == v1::SESSION_STATE_FINISHED ||
                        state == v1::SESSION_STATE_CANCELLED || state == v1::SESSION_STATE_FAILED));
    if (!newer && final_state && frame_number_ > 0) {
      finished_ = true;
      reactor_->Finish(Status::OK);
      return;
    }
    // Shutting down: the subscriber has the final state; tell it to come back after the restart.
    if (!newer && svc_.draining() && frame_number_ > 0) {
      finished_ = true;
      reactor_->Finish(Status(StatusCode::UNAVAILABLE,
                              "server shutting down; the session is checkpointed, attach again"));
      return;
    }
    const bool heartbeat =
        std::chrono::duration<double>(Clock::now() - last_write_).count() >= heartbeat_;
    if (!newer && !heartbeat) return;
    scheduled_ = true;
    pool_.post([self = shared_from_this()] { self->produce(); });
  }

  void write_done(bool ok) {
    {
      std::lock_guard lock(m_);
      in_flight_ = false;
      if (!ok || cancelled_) {
        if (!finished_ && reactor_) {
          finished_ = true;
          reactor_->Finish(Status(StatusCode::CANCELLED, "stream cancelled"));
        }
        return;
      }
    }
    kick();
  }
  void cancelled() {
    std::lock_guard lock(m_);
    cancelled_ = true;
    if (!in_flight_ && !finished_ && reactor_) {
      finished_ = true;
      reactor_->Finish(Status(StatusCode::CANCELLED, "stream cancelled"));
    }
  }
  void done() {
    std::lock_guard lock(m_);
    reactor_ = nullptr;
    finished_ = true;
  }

 private:
  // On the pool: builds the next frame against what this subscriber has, and writes it.
  void produce() {
    auto pub = session_->current();
    {
      std::lock_guard lock(m_);
      if (finished_ || !reactor_) {
        scheduled_ = false;
        return;
      }
    }
    frame_ = pub->header;
    const bool keyframe = frame_number_ == 0;
    frame_.set_kind(keyframe                       ? v1::Frame::KIND_KEYFRAME
                    : pub->version > sent_version_ ? v1::Frame::KIND_DELTA
                                                   : v1::Frame::KIND_HEARTBEAT);
    frame_.set_frame_number(frame_number_);
    const auto& q = session_->quant;
    if (keyframe && geometry_) {
      auto* qz = frame_.mutable_quantization();
      qz->set_origin_x(q.origin[0]);
      qz->set_origin_y(q.origin[1]);
      qz->set_origin_z(q.origin[2]);
      qz->set_range(q.range);
      qz->set_bits(q.bits);
    }
    std::optional<Status> failure;
    if (geometry_ && pub->mesh && pub->mesh != sent_mesh_) {
      try {
        const auto t0 = Clock::now();
        const PatchStats st = make_patch(*pub->mesh, view_, q, frame_.mutable_patch());
        spdlog::debug(
            "session {}: frame {} (iteration {}): {} faces, {} vertices, {} moved, {} + {} "
            "removed; {} bytes, encoded in {:.2f} ms",
            session_->id, frame_number_, frame_.iteration(), st.faces_upserted, st.vertices_sent,
            st.vertices_moved, st.faces_removed, st.vertices_removed, frame_.ByteSizeLong(),
            std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
        sent_mesh_ = pub->mesh;
      } catch (const std::exception& e) {
        failure = Status(StatusCode::INTERNAL, std::string("delta encoding: ") + e.what());
      }
    }
    std::lock_guard lock(m_);
    scheduled_ = false;
    if (finished_ || !reactor_) return;
    if (failure) {
      finished_ = true;
      reactor_->Finish(*failure);
      return;
    }
    record_metrics();
    ++frame_number_;
    in_flight_ = true;
    sent_version_ = pub->version;
    last_write_ = Clock::now();
    reactor_->StartWrite(&frame_);
  }

  // Frame counters, and the latency of every edit this frame is the first to carry.
  void record_metrics() {
    svc_.metrics().add_frame(frame_.kind(), frame_.ByteSizeLong());
    // A keyframe answers only the edits that arrived after this subscriber attached: the older
    // ones waited for someone to attach, so they leave the histogram unobserved.
    const bool keyframe = frame_.kind() == v1::Frame::KIND_KEYFRAME;
    const auto now = Clock::now();
    std::lock_guard lock(session_->m);
    auto& arrivals = session_->edit_arrivals;
    while (!arrivals.empty() && arrivals.front().first <= frame_.last_applied_seq()) {
      if (!keyframe || arrivals.front().second >= attached_)
        svc_.metrics().observe_edit_to_frame(
            std::chrono::duration<double>(now - arrivals.front().second).count());
      arrivals.pop_front();
    }
  }

  std::shared_ptr<Session> session_;
  RemeshService& svc_;
  WorkerPool& pool_;
  const double heartbeat_;
  const bool geometry_;
  std::recursive_mutex m_;  // recursive: a reaction might run inline from StartWrite/Finish
  grpc::ServerWriteReactor<v1::Frame>* reactor_ = nullptr;
  bool in_flight_ = false, scheduled_ = false, finished_ = false, cancelled_ = false;
  std::uint64_t sent_version_ = 0, frame_number_ = 0;
  std::shared_ptr<const MeshState> sent_mesh_;
  SubscriberView view_;
  v1::Frame frame_;  // the write in flight (one at a time)
  Clock::time_point last_write_ = Clock::now();
  const Clock::time_point attached_ = Clock::now();
};

class AttachReactor : public grpc::ServerWriteReactor<v1::Frame> {
 public:
  explicit AttachReactor(std::shared_ptr<Subscriber> s) : sub_(std::move(s)) {
    sub_->set_reactor(this);
  }
  void OnWriteDone(bool ok) override { sub_->write_done(ok); }
  void OnCancel() override { sub_->cancelled(); }
  void OnDone() override {
    sub_->done();
    delete this;
  }

 private:
  std::shared_ptr<Subscriber> sub_;
};

class FailedWriteReactor : public grpc::ServerWriteReactor<v1::Frame> {
 public:
  explicit FailedWriteReactor(const Status& s) { Finish(s); }
  void OnDone() override { delete this; }
};

void Session::notify() {
  std::vector<std::shared_ptr<Subscriber>> subs;
  {
    std::lock_guard lock(m);
    for (auto& w : subscribers)
      if (auto s = w.lock()) subs.push_back(std::move(s));
  }
  for (auto& s : subs) s->kick();
}

bool Session::has_live_subscribers() {
  std::vector<std::shared_ptr<Subscriber>> subs;
  {
    std::lock_guard lock(m);
    std::erase_if(subscribers, [](const auto& w) { return w.expired(); });
    for (auto& w : subscribers)
      if (auto s = w.lock()) subs.push_back(std::move(s));
  }
  return std::any_of(subs.begin(), subs.end(), [](auto& s) { return s->live(); });
}

// ---------------------------------------------------------------------------------------------
// Helpers

namespace {

std::string random_hex(std::size_t bytes) {
  static thread_local std::random_device rd;
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < bytes; ++i) {
    const unsigned b = rd() & 0xffu;
    out += digits[b >> 4];
    out += digits[b & 15];
  }
  return out;
}

bool equal_constant_time(const std::string& a, const std::string& b) {
  if (a.size() != b.size()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

Status to_edge_targets(const v1::Targets& t, double mean_edge, EdgeTargets* out) {
  try {
    switch (t.choice_case()) {
      case v1::Targets::kTargetEdge:
        *out = EdgeTargets::from_length(t.target_edge());
        break;
      case v1::Targets::kTargetEdgeRel:
        if (!(t.target_edge_rel() > 0) || !std::isfinite(t.target_edge_rel()))
          return Status(StatusCode::INVALID_ARGUMENT, "target_edge_rel must be positive");
        *out = EdgeTargets::from_length(t.target_edge_rel() * mean_edge);
        break;
      case v1::Targets::kBand:
        *out = EdgeTargets::from_band(t.band().eps_min(), t.band().eps_max());
        break;
      default:
        return Status(StatusCode::INVALID_ARGUMENT,
                      "targets: give one of target_edge, target_edge_rel or band");
    }
    out->validate();
  } catch (const InputError& e) {
    return Status(StatusCode::INVALID_ARGUMENT, e.what());
  }
  return Status::OK;
}

// About how many faces a surface of `area` gets at edge length L (equilateral triangles).
double expected_faces(double area, double target) {
  return area / (std::sqrt(3.0) / 4.0 * target * target);
}

Status check_face_estimate(double area, const EdgeTargets& t, std::size_t max_faces) {
  const double est = expected_faces(area, t.target());
  if (est > static_cast<double>(max_faces)) {
    std::ostringstream msg;
    msg << "max-faces: target edge " << t.target() << " would give about "
        << static_cast<long long>(est) << " faces, more than the server's --max-faces "
        << max_faces;
    return Status(StatusCode::RESOURCE_EXHAUSTED, msg.str());
  }
  return Status::OK;
}

LoadedMesh load_draco(std::string_view bytes, const std::string& name, const LoadOptions& opt) {
  wire::Geometry g;
  try {
    g = wire::decode(bytes, false);
  } catch (const wire::CodecError& e) {
    throw InputError(name + ": " + e.what());
  }
  if (g.faces.empty()) throw InputError(name + ": Draco file holds a point cloud, not a mesh");
  PolygonSoup soup;
  soup.name = name;
  soup.format = "draco";
  for (const auto& p : g.positions) soup.add_point(Vec3(p[0], p[1], p[2]));
  for (const auto& f : g.faces) {
    for (auto c : f) soup.corners.push_back(c);
    soup.close_polygon();
  }
  return build_mesh(soup, opt);
}

double surface_area(const Mesh& m) {
  double a = 0;
  for (auto f : m.faces()) {
    auto it = m.cfv_iter(f);
    const Vec3 p0 = m.point(*it++), p1 = m.point(*it++), p2 = m.point(*it);
    a += 0.5 * OpenMesh::cross(p1 - p0, p2 - p0).norm();
  }
  return a;
}

// The quality figures of the session's M (with s.engine_m held). `step`: the ChangeSet of the
// one step since the last call, so that only what it touched is measured again (FrameQuality);
// null: everything.
void fill_quality(v1::Frame& h, Session& s, const ChangeSet* step) {
  const FrameFigures q = s.frame_quality.figures(s.engine->mesh(), step);
  auto* sq = h.mutable_quality();
  sq->set_min_angle(q.min_angle);
  sq->set_mean_quality(q.mean_quality);
  sq->set_percent_valence_6(q.percent_valence_6);
  sq->set_mean_edge_length(q.mean_edge_length);
  h.set_num_vertices(static_cast<std::uint32_t>(q.vertices));
  h.set_num_faces(static_cast<std::uint32_t>(q.faces));
}

std::string state_name(v1::SessionState s) { return v1::SessionState_Name(s); }

// The engine parameters of a new session: targets (optional with a sizing field: its median),
// features, sizing, region. *snap: FEATURES_MODE_SNAP (the session snaps later).
Status engine_params(const v1::SessionParams& params, const Mesh& d, double mean_edge,
                     RemeshParams* out, bool* snap) {
  const bool sizing = params.sizing().mode() != v1::SIZING_MODE_UNSPECIFIED;
  const bool targets =
      params.has_targets() && params.targets().choice_case() != v1::Targets::CHOICE_NOT_SET;
  if (targets || !sizing)
    if (Status st = to_edge_targets(params.targets(), mean_edge, &out->targets); !st.ok())
      return st;
  const double target = out->targets.target();
  if (Status st = to_sizing(params.sizing(), d, targets ? &target : nullptr, &out->sizing);
      !st.ok())
    return st;
  if (!targets) {
    try {
      out->targets = EdgeTargets::from_length(out->sizing->median());
      out->targets.validate();
    } catch (const InputError& e) {
      return Status(StatusCode::INVALID_ARGUMENT, std::string("sizing: ") + e.what());
    }
  }
  if (Status st = to_features(params.features(), d, &out->skeleton, snap); !st.ok()) return st;
  if (Status st = to_region(params.region(), d, "region", &out->region); !st.ok()) return st;
  return Status::OK;
}

// Publishes the first state of a new or restored session (nobody else holds it yet) and returns
// that header.
v1::Frame publish_first(Session& s) {
  auto mesh = s.picture.take(s.engine->mesh(), s.quant, s.engine->skeleton(), nullptr);
  const EdgeTargets band = s.engine->params().targets;
  v1::Frame fig;
  fill_quality(fig, s, nullptr);
  // The keyframe carries a distance too, so that a viewer's plot starts at the state it is shown
  // (0 for a new session, whose M is D; a restored one's at its iteration). Also builds D's side
  // of the estimate, which the later measurements reuse.
  s.distance.measure(*s.engine, s.iteration(), fig);
  fig.set_iteration(s.iteration());
  fig.set_last_applied_seq(s.engine_seq);
  fig.set_eps_min(band.eps_min);
  fig.set_eps_max(band.eps_max);
  fig.set_iterations_cap(s.cap);
  std::lock_guard lock(s.m);
  fig.set_state(s.state);
  s.publish_locked([&](v1::Frame& h) { h = fig; }, mesh);
  return fig;
}

// The distance figure of a new picture, when due (SessionDistance::due): a stopping session's
// last step is always measured. With s.engine_m held, on the pool.
void fill_distance(Session& s, bool stepped, v1::Frame& fig) {
  const std::uint32_t iteration = s.iteration();
  bool final = iteration >= s.cap || s.engine->converged();
  {
    std::lock_guard lock(s.m);
    final = final || (stepped && !s.run_to_cap && s.pending_steps <= 1);
  }
  if (s.distance.due(*s.engine, iteration, final)) s.distance.measure(*s.engine, iteration, fig);
}

// One round of a session on the pool: apply pending edits, maybe run one iteration, publish.
// What apply_edits did.
struct Applied {
  std::uint64_t seq = 0;         // the last accepted seq, now taken into account
  bool targets_changed = false;  // new targets (take effect at the next step)
  bool changed = false;          // anything changed (for the checkpoint)
  bool geometry = false;         // M's positions changed (capture a new picture)
  std::string notes;             // edits skipped, and why (for the frame's message)
};

// With s.engine_m held: hands the engine the accepted edits it has not seen, in seq order (new
// targets take effect at its next step). A failure to set targets fails the session (*failure);
// a structural edit that fails is skipped with a note.
Applied apply_edits(Session& s, std::string* failure) {
  Applied a;
  std::optional<EdgeTargets> targets;
  std::deque<PendingEdit> edits;
  {
    std::lock_guard lock(s.m);
    targets = std::exchange(s.pending_targets, std::nullopt);
    edits.swap(s.pending_edits);
    a.seq = s.seq_to_apply;
  }
  if (targets) {
    a.targets_changed = a.changed = true;
    try {
      s.engine->set_targets(*targets);
      s.engine->reset_focus();  // new targets concern all of M (or its region), not an edit
    } catch (const std::exception& e) {
      *failure = e.what();
    }
  }
  if (!edits.empty()) s.changed_outside_step();  // they may move M outside a step
  for (const PendingEdit& e : edits) {
    const std::string why = apply_structural_edit(s, e, &a.geometry);
    a.changed = true;
    // A skeleton edit changes the skeleton the frames carry, and its recovery moves, flips and
    // splits; a new picture is due for any edit that took effect.
    if (why.empty()) {
      a.geometry = true;
      continue;
    }
    spdlog::warn("session {}: edit {} not applied: {}", s.id, e.seq, why);
    if (!a.notes.empty()) a.notes += "; ";
    a.notes += "edit " + std::to_string(e.seq) + " not applied: " + why;
  }
  s.engine_seq = a.seq;
  return a;
}

// FEATURES_MODE_SNAP: once the session has run its features-off iterations, snap (with
// s.engine_m held). Returns whether it snapped (M moved).
bool snap_if_due(Session& s) {
  if (!s.snap_pending || s.iteration() < kSnapAfterIterations) return false;
  s.snap_pending = false;
  s.changed_outside_step();
  const SnapReport r = s.engine->snap_features();
  spdlog::info("session {}: snapped {} vertices to edges, {} to corners; {} bone edges", s.id,
               r.snapped_to_edge, r.snapped_to_corner, r.bone_edges);
  return true;
}

// Sets the state after a failure. Call with s.m held.
void fail_locked(Session& s) {
  s.state = v1::SESSION_STATE_FAILED;
  s.pending_steps = 0;
  s.run_to_cap = false;
}

// Edits reach subscribers without waiting for the session's next round (which may sit behind
// other sessions' rounds in the pool): run on the frame pool, this applies them and publishes the
// header. When an iteration holds the engine, that round publishes them right after its step.
// The header fields every published version sets: where the engine is, the last seq it took in,
// the state and the cap (m held), the band, and the note (a failure first). Notes stay in later
// frames until replaced: a subscriber that skips a version still sees them (they name their seq).
void set_progress(v1::Frame& h, const Session& s, std::uint32_t iteration, std::uint64_t seq,
                  const EdgeTargets& band, const std::string& failure, const std::string& notes) {
  h.set_iteration(iteration);
  h.set_last_applied_seq(seq);
  h.set_state(s.state);
  h.set_iterations_cap(s.cap);  // edits grow it (Session::grant_budget_locked)
  h.set_eps_min(band.eps_min);
  h.set_eps_max(band.eps_max);
  if (!failure.empty())
    h.set_message(failure);
  else if (!notes.empty())
    h.set_message(notes);
}

// The element figures of a new picture (`fig` from fill_quality), and its distance figure if
// one was measured (fill_distance; otherwise the previous one stays, naming its iteration).
void set_picture(v1::Frame& h, const v1::Frame& fig) {
  *h.mutable_quality() = fig.quality();
  if (fig.has_distance()) *h.mutable_distance() = fig.distance();
  h.set_num_vertices(fig.num_vertices());
  h.set_num_faces(fig.num_faces());
}

void publish_edits(std::shared_ptr<Session> s) {
  std::unique_lock elock(s->engine_m, std::try_to_lock);
  if (!elock.owns_lock()) return;
  {
    std::lock_guard lock(s->m);
    if (s->closed ||
        (s->seq_to_apply == s->engine_seq && !s->pending_targets && s->pending_edits.empty()))
      return;
    // A handle transform solves a linear system and rebuilds the engine: it waits for the
    // session's own round on the iteration pool (already scheduled) instead of holding up frames.
    for (const auto& e : s->pending_edits)
      if (e.kind == PendingEdit::Handle) return;
  }
  std::string failure;
  const Applied a = apply_edits(*s, &failure);
  const auto iteration = s->iteration();
  const EdgeTargets band = s->engine->params().targets;
  // A skeleton edit changes the skeleton and its recovery changes M: the frame that carries the
  // edit's seq carries that picture too.
  std::shared_ptr<const MeshState> mesh;
  v1::Frame fig;
  if (a.geometry && failure.empty()) {
    mesh = s->picture.take(s->engine->mesh(), s->quant, s->engine->skeleton(), nullptr);
    fill_quality(fig, *s, nullptr);
  }
  // Published before the engine is let go: a round of run_session waiting for it would otherwise
  // publish this seq first, with the picture from before the edit.
  {
    std::lock_guard lock(s->m);
    if (s->closed) return;
    if (!failure.empty()) fail_locked(*s);
    if (a.changed) s->dirty = true;
    s->publish_locked(
        [&](v1::Frame& h) {
          set_progress(h, *s, iteration, a.seq, band, failure, a.notes);
          if (mesh) set_picture(h, fig);
        },
        mesh);
  }
  elock.unlock();
  if (!failure.empty()) spdlog::warn("session {}: {}", s->id, failure);
  s->notify();
}

void run_session(std::shared_ptr<Session> s, RemeshService& svc) {
  const ServiceOptions& opt = svc.options();
  const bool draining = svc.draining();
  std::unique_lock elock(s->engine_m);
  {
    std::lock_guard lock(s->m);
    if (s->closed) {
      s->scheduled = false;
      return;
    }
  }
  std::string failure;
  Applied edits = apply_edits(*s, &failure);
  // Merges a later apply_edits into `edits` (the frame reports both).
  auto merge = [&](const Applied& later) {
    edits.seq = later.seq;
    edits.targets_changed |= later.targets_changed;
    edits.changed |= later.changed;
    edits.geometry |= later.geometry;
    if (later.notes.empty()) return;
    if (!edits.notes.empty()) edits.notes += "; ";
    edits.notes += later.notes;
  };
  bool do_step = false;
  {
    std::lock_guard lock(s->m);
    // While the server shuts down no iteration starts (the checkpoint keeps the state RUNNING).
    do_step = !draining && s->state == v1::SESSION_STATE_RUNNING &&
              (s->pending_steps > 0 || s->run_to_cap) && s->iteration() < s->cap;
  }
  ChangeSet cs;
  bool stepped = false, snapped = false;
  if (do_step && failure.empty()) {
    try {
      cs = s->engine->step();
      stepped = true;
      svc.metrics().add_iteration();
      snapped = snap_if_due(*s);
    } catch (const std::exception& e) {
      failure = std::string("iteration failed: ") + e.what();
      s->changed_outside_step();  // M may have changed halfway
    }
    // Edits that arrived during the step go out with this frame, not a round later.
    if (failure.empty()) merge(apply_edits(*s, &failure));
  }
  std::shared_ptr<const MeshState> mesh;
  v1::Frame fig;
  if (stepped || snapped || edits.geometry) {
    mesh = s->picture.take(s->engine->mesh(), s->quant, s->engine->skeleton(),
                           stepped ? &cs : nullptr);
    fill_quality(fig, *s, stepped ? &cs : nullptr);
    fill_distance(*s, stepped, fig);
    if (fig.num_faces() > opt.max_faces)
      failure = "max-faces: the mesh has " + std::to_string(fig.num_faces()) +
                " faces, more than the server's --max-faces " + std::to_string(opt.max_faces);
  }
  const std::uint64_t seq = edits.seq;
  const auto iteration = s->iteration();
  const bool converged = s->engine->converged();
  const EdgeTargets band = s->engine->params().targets;
  elock.unlock();

  bool again = false, checkpoint = false, unapplied = false;
  {
    std::lock_guard lock(s->m);
    if (s->closed) {
      s->scheduled = false;
      return;
    }
    // Edits that arrived after this round's last look (during the picture and figures) found the
    // engine busy; publish_edits applies them as soon as it is free, instead of the round after
    // this one, which waits its turn behind every other session's (the 1 % of edits that took
    // 250 ms and more with 50 sessions).
    unapplied = s->seq_to_apply != seq;
    if (stepped && s->pending_steps > 0) --s->pending_steps;
    if (!failure.empty()) {
      fail_locked(*s);
    } else {
      s->settle_round_locked(iteration, converged, seq);
    }
    s->publish_locked(
        [&](v1::Frame& h) {
          set_progress(h, *s, iteration, seq, band, failure, edits.notes);
          h.set_converged(converged);
          if (mesh) set_picture(h, fig);
          if (stepped) {
            auto* c = h.mutable_counts();
            c->set_splits(static_cast<std::uint32_t>(cs.counts.splits));
            c->set_collapses(static_cast<std::uint32_t>(cs.counts.collapses));
            c->set_flips(static_cast<std::uint32_t>(cs.counts.flips));
            c->set_moves(static_cast<std::uint32_t>(cs.counts.moves));
          }
        },
        mesh);
    again = !draining && (s->state == v1::SESSION_STATE_RUNNING || s->pending_targets.has_value() ||
                          !s->pending_edits.empty() || s->seq_to_apply != seq);
    s->scheduled = again;
    if (stepped) ++s->iterations_since_checkpoint;
    if (stepped || edits.changed) s->dirty = true;
    // Checkpoint every N iterations, and whenever the session comes to rest after a change.
    checkpoint =
        !draining && s->dirty && (s->iterations_since_checkpoint >= opt.checkpoint_every || !again);
    if (checkpoint) {
      s->iterations_since_checkpoint = 0;
      s->dirty = false;
    }
  }
  if (!failure.empty()) spdlog::warn("session {}: {}", s->id, failure);
  s->notify();
  if (unapplied) svc.frame_pool().post([s] { publish_edits(s); });
  // A running session's checkpoint is captured here (the engine is free, 8-11 ms at 110k faces)
  // but encoded and written (20-70 ms, most of it the fsync) in a task of its own on the worker
  // pool, so the next iteration need not wait for the disk (on the frame pool it would hold up
  // frames and edit publication instead); a session coming to rest writes it before this round
  // ends.
  std::optional<RemeshService::CapturedCheckpoint> captured;
  if (checkpoint) captured = svc.capture_checkpoint(s);
  if (captured && again)
    svc.pool().post([s, &svc, c = std::move(*captured)] { svc.store_checkpoint(s, c); });
  else if (captured)
    svc.store_checkpoint(s, *captured);
  if (again) svc.pool().post([s, &svc] { run_session(s, svc); });
}

// Starts a round unless one is queued or running. Call with s->m held.
void schedule_locked(const std::shared_ptr<Session>& s, RemeshService& svc) {
  if (s->scheduled) return;
  s->scheduled = true;
  svc.pool().post([s, &svc] { run_session(s, svc); });
}

// CreateSession: collects the chunks, then builds the session on the pool.
class CreateReactor : public grpc::ServerReadReactor<v1::CreateSessionChunk> {
 public:
  CreateReactor(RemeshService* svc, v1::CreateSessionResponse* response, bool job)
      : svc_(svc), response_(response), job_(job) {
    StartRead(&chunk_);
  }
  void OnReadDone(bool ok) override {
    if (!ok) {  // the client finished writing
      if (!have_params_) {
        Finish(Status(StatusCode::INVALID_ARGUMENT, "CreateSession: no parameters were sent"));
        return;
      }
      svc_->pool().post(
          [this] { Finish(svc_->create_session(params_, std::move(bytes_), job_, response_)); });
      return;
    }
    if (!have_params_) {
      if (!chunk_.has_params()) {
        Finish(Status(StatusCode::INVALID_ARGUMENT,
                      "CreateSession: the first message must carry the parameters"));
        return;
      }
      params_ = chunk_.params();
      have_params_ = true;
      if (svc_->num_sessions() >= svc_->options().max_sessions) {
        Finish(Status(StatusCode::RESOURCE_EXHAUSTED,
                      "max-sessions: the server already holds " +
                          std::to_string(svc_->options().max_sessions) + " sessions"));
        return;
      }
    } else if (chunk_.has_params()) {
      Finish(Status(StatusCode::INVALID_ARGUMENT,
                    "CreateSession: parameters are allowed in the first message only"));
      return;
    }
    if (bytes_.size() + chunk_.data().size() > svc_->options().max_upload_bytes) {
      Finish(Status(StatusCode::RESOURCE_EXHAUSTED,
                    "max-upload-bytes: the upload exceeds the server's limit of " +
                        std::to_string(svc_->options().max_upload_bytes) + " bytes"));
      return;
    }
    bytes_ += chunk_.data();
    StartRead(&chunk_);
  }
  void OnDone() override { delete this; }

 private:
  RemeshService* svc_;
  v1::CreateSessionResponse* response_;
  const bool job_;
  v1::CreateSessionChunk chunk_;
  v1::SessionParams params_;
  bool have_params_ = false;
  std::string bytes_;
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// RemeshService

RemeshService::RemeshService(ServiceOptions options)
    : options_(options),
      pool_(std::make_unique<WorkerPool>(options.workers)),
      frame_pool_(std::make_unique<WorkerPool>(options.workers)) {
  options_.heartbeat_seconds = std::clamp(options_.heartbeat_seconds, 0.05, 10.0);
  options_.checkpoint_every = std::max<std::uint32_t>(options_.checkpoint_every, 1);
  restore_checkpoints();
  ticker_ = std::thread([this] { ticker(); });
}

// ---------------------------------------------------------------------------------------------
// Checkpoints and shutdown

std::string RemeshService::checkpoint_path(const std::string& session_id) const {
  return (std::filesystem::path(options_.checkpoint_dir) / (session_id + ".ckpt")).string();
}

void RemeshService::write_checkpoint(const std::shared_ptr<Session>& s) {
  if (options_.checkpoint_dir.empty()) return;
  if (auto c = capture_checkpoint(s)) store_checkpoint(s, *c);
}

std::optional<RemeshService::CapturedCheckpoint> RemeshService::capture_checkpoint(
    const std::shared_ptr<Session>& s) {
  if (options_.checkpoint_dir.empty()) return std::nullopt;
  // Captures are numbered under checkpoint_m, in the order of the states they hold, so that a
  // later picture is never overwritten by an earlier one (store_checkpoint).
  std::lock_guard lock(s->checkpoint_m);
  if (s->checkpoint_deleted) return std::nullopt;
  const auto t0 = Clock::now();
  CapturedCheckpoint c{std::make_shared<CheckpointData>(checkpoint_of(*s)),
                       ++s->checkpoint_captured, 0.0};
  c.capture_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return c;
}

void RemeshService::store_checkpoint(const std::shared_ptr<Session>& s,
                                     const CapturedCheckpoint& c) {
  std::lock_guard lock(s->checkpoint_m);
  if (s->checkpoint_deleted || c.number <= s->checkpoint_stored) return;
  const std::string path = checkpoint_path(s->id);
  try {
    const auto t0 = Clock::now();
    const std::string bytes = encode_checkpoint(*c.data);
    write_file_atomically(path, bytes);
    s->checkpoint_stored = c.number;
    metrics_.add_checkpoint(true);
    spdlog::debug(
        "session {}: checkpoint at iteration {}: {} bytes, captured in {:.1f} ms, written in "
        "{:.1f} ms",
        s->id, c.data->iteration, bytes.size(), c.capture_ms,
        std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  } catch (const std::exception& e) {
    metrics_.add_checkpoint(false);
    spdlog::error("session {}: checkpoint {} not written: {}", s->id, path, e.what());
    std::lock_guard sl(s->m);
    s->dirty = true;  // try again next time
  }
}

void RemeshService::delete_checkpoint(const std::shared_ptr<Session>& s) {
  if (options_.checkpoint_dir.empty()) return;
  std::lock_guard lock(s->checkpoint_m);
  s->checkpoint_deleted = true;
  std::error_code ec;
  std::filesystem::remove(checkpoint_path(s->id), ec);
  if (ec) spdlog::warn("session {}: cannot delete its checkpoint: {}", s->id, ec.message());
}

// A closed session leaves the table; its checkpoint goes too (on the pool: a write may be in
// progress and the caller may be a gRPC thread).
void RemeshService::forget(const std::shared_ptr<Session>& s) {
  {
    std::lock_guard lock(sessions_m_);
    sessions_.erase(s->id);
    metrics_.set_sessions(sessions_.size());
  }
  pool_->post([this, s] { delete_checkpoint(s); });
}

void RemeshService::restore_checkpoints() {
  if (options_.checkpoint_dir.empty()) return;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(options_.checkpoint_dir, ec);
  if (ec)
    throw std::runtime_error("checkpoint folder " + options_.checkpoint_dir + ": " + ec.message());
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(options_.checkpoint_dir, ec)) {
    const std::string path = entry.path().string();
    if (entry.path().extension() == ".tmp") {
      spdlog::warn("checkpoint {}: an interrupted write, removed", path);
      fs::remove(entry.path(), ec);
    } else if (entry.path().extension() == ".ckpt" && entry.is_regular_file()) {
      files.push_back(path);
    }
  }
  if (ec)
    throw std::runtime_error("checkpoint folder " + options_.checkpoint_dir + ": " + ec.message());
  std::sort(files.begin(), files.end());
  for (const auto& path : files) restore_checkpoint(path);
  if (!files.empty())
    spdlog::info("restored {} of {} checkpoints from {}", sessions_.size(), files.size(),
                 options_.checkpoint_dir);
}

// One file: a bad one is reported, left in place and skipped; the server starts regardless.
void RemeshService::restore_checkpoint(const std::string& path) {
  std::shared_ptr<Session> s;
  try {
    const CheckpointData c = read_checkpoint(path);
    if (std::filesystem::path(path).stem().string() != c.session_id)
      throw CheckpointError(path + ": holds session " + c.session_id + ", not the file's name");
    s = session_from(c);
  } catch (const std::exception& e) {
    spdlog::error("checkpoint {} skipped: {}", path, e.what());
    return;
  }
  if (sessions_.size() >= options_.max_sessions) {
    spdlog::error("checkpoint {} skipped: max-sessions ({}) reached", path, options_.max_sessions);
    return;
  }
  publish_first(*s);
  sessions_[s->id] = s;
  metrics_.set_sessions(sessions_.size());
  spdlog::info("session {}: restored from {} at iteration {} ({}, last edit {})", s->id, path,
               s->iteration(), state_name(s->state), s->last_seq);
  // One round publishes any accepted edit the engine had not applied and resumes a running one.
  std::lock_guard lock(s->m);
  schedule_locked(s, *this);
}

void RemeshService::drain(std::chrono::system_clock::time_point deadline) {
  draining_ = true;
  std::vector<std::shared_ptr<Session>> all;
  {
    std::lock_guard lock(sessions_m_);
    for (auto& [id, s] : sessions_) all.push_back(s);
  }
  // Rounds in progress finish their iteration; no new one starts.
  for (auto& s : all) {
    for (;;) {
      {
        std::lock_guard lock(s->m);
        if (!s->scheduled) break;
      }
      if (std::chrono::system_clock::now() >= deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  // The final frame of every stream: the state as checkpointed, with a note.
  for (auto& s : all) {
    {
      std::lock_guard lock(s->m);
      s->publish_locked([](v1::Frame& h) { h.set_message("server shutting down"); });
    }
    s->notify();
  }
}

void RemeshService::checkpoint_all() {
  std::vector<std::shared_ptr<Session>> all;
  {
    std::lock_guard lock(sessions_m_);
    for (auto& [id, s] : sessions_) all.push_back(s);
  }
  for (auto& s : all) write_checkpoint(s);
  if (!all.empty() && !options_.checkpoint_dir.empty())
    spdlog::info("checkpointed {} sessions to {}", all.size(), options_.checkpoint_dir);
}

RemeshService::~RemeshService() { stop(); }

void RemeshService::stop() {
  {
    std::lock_guard lock(tick_m_);
    if (stopping_) return;
    stopping_ = true;
  }
  tick_cv_.notify_all();
  if (ticker_.joinable()) ticker_.join();
  pool_->stop();
  frame_pool_->stop();
  std::lock_guard lock(sessions_m_);
  sessions_.clear();
  metrics_.set_sessions(0);
}

std::size_t RemeshService::num_sessions() const {
  std::lock_guard lock(sessions_m_);
  return sessions_.size();
}

void RemeshService::ticker() {
  const auto period =
      std::chrono::duration<double>(std::min(0.5, std::max(0.01, options_.heartbeat_seconds / 4)));
  std::unique_lock lock(tick_m_);
  while (!tick_cv_.wait_for(lock, period, [&] { return stopping_; })) {
    lock.unlock();
    std::vector<std::shared_ptr<Session>> all;
    {
      std::lock_guard sl(sessions_m_);
      for (auto& [id, s] : sessions_) all.push_back(s);
    }
    for (auto& s : all) {
      s->notify();  // heartbeats
      const bool attached = s->has_live_subscribers();
      bool expire = false;
      {
        std::lock_guard sl(s->m);
        if (attached) s->last_activity = Clock::now();
        expire = s->state != v1::SESSION_STATE_RUNNING &&
                 std::chrono::duration<double>(Clock::now() - s->last_activity).count() >
                     options_.idle_timeout_seconds;
        if (expire) {
          s->closed = true;
          s->state = v1::SESSION_STATE_CLOSED;
          s->publish_locked([](v1::Frame& h) {
            h.set_state(v1::SESSION_STATE_CLOSED);
            h.set_message("closed after the idle timeout");
          });
        }
      }
      if (expire) {
        spdlog::info("session {}: idle timeout, closed", s->id);
        forget(s);
      }
    }
    lock.lock();
  }
}

Status RemeshService::find(const v1::SessionRef& ref, std::shared_ptr<Session>* out) const {
  if (ref.session_id().empty()) return Status(StatusCode::INVALID_ARGUMENT, "session id missing");
  std::shared_ptr<Session> s;
  {
    std::lock_guard lock(sessions_m_);
    auto it = sessions_.find(ref.session_id());
    if (it != sessions_.end()) s = it->second;
  }
  if (!s) return Status(StatusCode::NOT_FOUND, "session " + ref.session_id() + " not found");
  if (!equal_constant_time(ref.token(), s->token))
    return Status(StatusCode::PERMISSION_DENIED, "wrong token for session " + ref.session_id());
  {
    std::lock_guard lock(s->m);
    s->last_activity = Clock::now();
  }
  *out = std::move(s);
  return Status::OK;
}

bool RemeshService::inspect(const std::string& session_id,
                            const std::function<void(const Remesher&)>& fn) {
  std::shared_ptr<Session> s;
  {
    std::lock_guard lock(sessions_m_);
    auto it = sessions_.find(session_id);
    if (it == sessions_.end()) return false;
    s = it->second;
  }
  std::lock_guard elock(s->engine_m);
  fn(*s->engine);
  return true;
}

Status RemeshService::create_session(const v1::SessionParams& params, std::string bytes, bool start,
                                     v1::CreateSessionResponse* response) {
  static const std::vector<std::string> formats{"obj", "off", "ply", "stl", "draco"};
  const std::string format = params.format();
  if (std::find(formats.begin(), formats.end(), format) == formats.end())
    return Status(StatusCode::INVALID_ARGUMENT,
                  "format must be one of obj, off, ply, stl, draco (got \"" + format + "\")");
  if (params.iterations() > options_.max_iterations)
    return Status(StatusCode::INVALID_ARGUMENT,
                  "iterations: " + std::to_string(params.iterations()) +
                      " exceeds the server's maximum of " +
                      std::to_string(options_.max_iterations));
  const std::string name = params.name().empty() ? "upload." + format : params.name();
  LoadOptions load;
  load.repair = params.repair();
  load.max_faces = options_.max_faces;
  auto s = std::make_shared<Session>();
  try {
    LoadedMesh loaded = format == "draco" ? load_draco(bytes, name, load)
                                          : load_mesh_from_memory(bytes, format, name, load);
    bytes.clear();
    bytes.shrink_to_fit();
    s->mean_edge = mean_edge_length(loaded.mesh);
    s->area = surface_area(loaded.mesh);
    RemeshParams rp;
    if (Status st = engine_params(params, loaded.mesh, s->mean_edge, &rp, &s->snap_pending);
        !st.ok())
      return st;
    if (Status st = check_face_estimate(s->area, rp.targets, options_.max_faces); !st.ok())
      return st;
    if (Status st = to_active_set(params.active_set(), /*batch=*/start, &rp.active_set); !st.ok())
      return st;
    if (Status st = check_region_map(params.region_map()); !st.ok()) return st;
    rp.active_set.probe = rp.active_set.probe && options_.active_set_probe;
    rp.relax_in_classes = options_.relax_in_classes;
    rp.relax_parts = options_.relax_parts;
    rp.threads = 0;
    const auto& r = loaded.report;
    s->quant = wire::Quantization::for_box({r.bbox_min[0], r.bbox_min[1], r.bbox_min[2]},
                                           {r.bbox_max[0], r.bbox_max[1], r.bbox_max[2]});
    s->topology = std::make_shared<const Mesh>(loaded.mesh);
    s->engine = std::make_unique<Remesher>(std::move(loaded.mesh), rp);
    s->engine->reset_focus();  // with a region, the steps work on it alone
    s->region_map = params.region_map();
    apply_region_map(*s->engine, s->region_map);
  } catch (const LimitError& e) {
    return Status(StatusCode::RESOURCE_EXHAUSTED, std::string("max-faces: ") + e.what());
  } catch (const InputError& e) {
    return Status(StatusCode::INVALID_ARGUMENT, e.what());
  } catch (const std::exception& e) {
    return Status(StatusCode::INTERNAL, e.what());
  }
  s->cap = params.iterations() ? params.iterations() : options_.default_iterations;
  s->budget = s->cap;
  s->id = random_hex(12);
  s->token = random_hex(24);
  {
    const v1::Frame fig = publish_first(*s);
    response->set_num_vertices(fig.num_vertices());
    response->set_num_faces(fig.num_faces());
    response->set_eps_min(fig.eps_min());
    response->set_eps_max(fig.eps_max());
  }
  {
    std::lock_guard lock(sessions_m_);
    if (draining_)
      return Status(StatusCode::UNAVAILABLE, "the server is shutting down; no new sessions");
    if (sessions_.size() >= options_.max_sessions)
      return Status(StatusCode::RESOURCE_EXHAUSTED, "max-sessions: the server already holds " +
                                                        std::to_string(options_.max_sessions) +
                                                        " sessions");
    sessions_[s->id] = s;
    metrics_.set_sessions(sessions_.size());
  }
  if (start) {
    std::lock_guard lock(s->m);
    s->state = v1::SESSION_STATE_RUNNING;
    s->run_to_cap = true;
    schedule_locked(s, *this);
  }
  write_checkpoint(s);  // a session survives a crash from its creation on
  response->set_session_id(s->id);
  response->set_token(s->token);
  response->set_iterations(s->cap);
  spdlog::info("session {}: {} vertices, {} faces, target edge {}", s->id, response->num_vertices(),
               response->num_faces(), s->engine->params().targets.target());
  return Status::OK;
}

grpc::ServerReadReactor<v1::CreateSessionChunk>* RemeshService::CreateSession(
    grpc::CallbackServerContext*, v1::CreateSessionResponse* response) {
  return new CreateReactor(this, response, false);
}

grpc::ServerReadReactor<v1::CreateSessionChunk>* RemeshService::SubmitJob(
    grpc::CallbackServerContext*, v1::CreateSessionResponse* response) {
  return new CreateReactor(this, response, true);
}

grpc::ServerWriteReactor<v1::Frame>* RemeshService::Attach(grpc::CallbackServerContext*,
                                                           const v1::AttachRequest* request) {
  return subscribe(request, true);
}

grpc::ServerWriteReactor<v1::Frame>* RemeshService::WatchJob(grpc::CallbackServerContext*,
                                                             const v1::AttachRequest* request) {
  return subscribe(request, false);
}

grpc::ServerWriteReactor<v1::Frame>* RemeshService::subscribe(const v1::AttachRequest* request,
                                                              bool geometry) {
  std::shared_ptr<Session> s;
  if (Status st = find(request->session(), &s); !st.ok()) return new FailedWriteReactor(st);
  auto sub = std::make_shared<Subscriber>(s, *this, geometry);
  auto* reactor = new AttachReactor(sub);
  {
    std::lock_guard lock(s->m);
    s->subscribers.push_back(sub);
  }
  sub->kick();
  return reactor;
}

namespace {
// A structural edit's request checked against D (indices, edges, matrix); nothing is changed.
Status validate_structural(const Session& s, PendingEdit::Kind kind,
                           const google::protobuf::Message& request) {
  const Mesh& d = *s.topology;
  switch (kind) {
    case PendingEdit::Skeleton: {
      const auto& r = static_cast<const v1::EditSkeletonRequest&>(request);
      SkeletonSpec spec;
      if (Status st = to_skeleton_spec(r.remove(), d, "remove", &spec); !st.ok()) return st;
      return to_skeleton_spec(r.add(), d, "add", &spec);
    }
    case PendingEdit::Region: {
      RegionSpec spec;
      return to_region(static_cast<const v1::SetRegionRequest&>(request).region(), d, "region",
                       &spec);
    }
    case PendingEdit::Handle: {
      EditRegion region;
      Eigen::Matrix4d t;
      FairingOptions options;
      return to_handle_edit(static_cast<const v1::TransformHandleRequest&>(request), d, &region, &t,
                            &options);
    }
  }
  return Status(StatusCode::INVALID_ARGUMENT, "unknown edit");
}
}  // namespace

grpc::ServerUnaryReactor* RemeshService::edit(grpc::CallbackServerContext* ctx,
                                              const v1::SessionRef& ref, std::uint64_t seq,
                                              EditKind kind, std::uint32_t count,
                                              const v1::Targets* targets,
                                              v1::EditResponse* response,
                                              const StructuralRequest* structural) {
  const auto arrived = Clock::now();
  auto* reactor = ctx->DefaultReactor();
  std::shared_ptr<Session> s;
  if (Status st = find(ref, &s); !st.ok()) {
    reactor->Finish(st);
    return reactor;
  }
  auto fail = [&](StatusCode code, const std::string& msg) {
    reactor->Finish(Status(code, msg));
    return reactor;
  };
  if (seq == 0) return fail(StatusCode::INVALID_ARGUMENT, "seq must be > 0");
  std::optional<EdgeTargets> new_targets;
  if (kind == EditKind::SetTargets) {
    EdgeTargets t;
    if (Status st = to_edge_targets(*targets, s->mean_edge, &t); !st.ok()) {
      reactor->Finish(st);
      return reactor;
    }
    if (Status st = check_face_estimate(s->area, t, options_.max_faces); !st.ok()) {
      reactor->Finish(st);
      return reactor;
    }
    new_targets = t;
  }
  if (kind == EditKind::Step && count == 0)
    return fail(StatusCode::INVALID_ARGUMENT, "Step: count must be >= 1");
  std::optional<PendingEdit> pending;
  if (kind == EditKind::Structural) {
    if (Status st = validate_structural(*s, structural->kind, *structural->request); !st.ok()) {
      reactor->Finish(st);
      return reactor;
    }
    pending = PendingEdit{seq, structural->kind, structural->request->SerializeAsString()};
  }
  bool closed_now = false;
  {
    std::lock_guard lock(s->m);
    if (seq == s->last_seq) {  // a retry: acknowledged again, not re-applied
      *response = s->last_response;
      reactor->Finish(Status::OK);
      return reactor;
    }
    if (seq < s->last_seq)
      return fail(StatusCode::FAILED_PRECONDITION, "seq " + std::to_string(seq) +
                                                       " is not greater than the last accepted " +
                                                       std::to_string(s->last_seq));
    const auto state = s->state;
    const bool terminal = state == v1::SESSION_STATE_CANCELLED || state == v1::SESSION_STATE_FAILED;
    const std::uint32_t iteration = s->published->header.iteration();
    switch (kind) {
      case EditKind::Pause:
        if (state == v1::SESSION_STATE_RUNNING) s->state = v1::SESSION_STATE_PAUSED;
        s->pending_steps = 0;
        s->run_to_cap = false;
        break;
      case EditKind::Resume:
      case EditKind::Step:
        if (terminal)
          return fail(StatusCode::FAILED_PRECONDITION,
                      std::string("session is ") + state_name(state));
        if (iteration >= s->cap)
          return fail(StatusCode::FAILED_PRECONDITION,
                      "iteration cap " + std::to_string(s->cap) + " reached");
        s->state = v1::SESSION_STATE_RUNNING;
        if (kind == EditKind::Resume)
          s->run_to_cap = true;
        else
          s->pending_steps += count;
        break;
      case EditKind::Cancel:
        if (state != v1::SESSION_STATE_FAILED) s->state = v1::SESSION_STATE_CANCELLED;
        s->pending_steps = 0;
        s->run_to_cap = false;
        break;
      case EditKind::SetTargets:
        if (terminal)
          return fail(StatusCode::FAILED_PRECONDITION,
                      std::string("session is ") + state_name(state));
        s->pending_targets = new_targets;
        s->grant_budget_locked(iteration);
        break;
      case EditKind::Structural:
        if (terminal)
          return fail(StatusCode::FAILED_PRECONDITION,
                      std::string("session is ") + state_name(state));
        s->pending_edits.push_back(std::move(*pending));
        s->grant_budget_locked(iteration);
        break;
      case EditKind::Close:
        s->closed = true;
        s->state = v1::SESSION_STATE_CLOSED;
        s->publish_locked([seq](v1::Frame& h) {
          h.set_state(v1::SESSION_STATE_CLOSED);
          h.set_last_applied_seq(seq);
        });
        closed_now = true;
        break;
    }
    s->last_seq = seq;
    s->seq_to_apply = seq;
    s->dirty = true;
    // For the latency histogram; bounded, since nobody may be attached to take them.
    if (s->edit_arrivals.size() >= 256) s->edit_arrivals.pop_front();
    s->edit_arrivals.emplace_back(seq, arrived);
    response->set_seq(seq);
    response->set_state(s->state);
    response->set_iteration(iteration);
    response->set_iterations_cap(s->cap);
    s->last_response = *response;
    if (!closed_now) {
      schedule_locked(s, *this);
      frame_pool_->post([s] { publish_edits(s); });
    }
  }
  if (closed_now) forget(s);
  s->notify();
  reactor->Finish(Status::OK);
  return reactor;
}

grpc::ServerUnaryReactor* RemeshService::SetTargets(grpc::CallbackServerContext* ctx,
                                                    const v1::SetTargetsRequest* r,
                                                    v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::SetTargets, 0, &r->targets(), response);
}
grpc::ServerUnaryReactor* RemeshService::EditSkeleton(grpc::CallbackServerContext* ctx,
                                                      const v1::EditSkeletonRequest* r,
                                                      v1::EditResponse* response) {
  const StructuralRequest sr{PendingEdit::Skeleton, r};
  return edit(ctx, r->session(), r->seq(), EditKind::Structural, 0, nullptr, response, &sr);
}
grpc::ServerUnaryReactor* RemeshService::SetRegion(grpc::CallbackServerContext* ctx,
                                                   const v1::SetRegionRequest* r,
                                                   v1::EditResponse* response) {
  const StructuralRequest sr{PendingEdit::Region, r};
  return edit(ctx, r->session(), r->seq(), EditKind::Structural, 0, nullptr, response, &sr);
}
grpc::ServerUnaryReactor* RemeshService::TransformHandle(grpc::CallbackServerContext* ctx,
                                                         const v1::TransformHandleRequest* r,
                                                         v1::EditResponse* response) {
  const StructuralRequest sr{PendingEdit::Handle, r};
  return edit(ctx, r->session(), r->seq(), EditKind::Structural, 0, nullptr, response, &sr);
}
grpc::ServerUnaryReactor* RemeshService::Pause(grpc::CallbackServerContext* ctx,
                                               const v1::EditRequest* r,
                                               v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::Pause, 0, nullptr, response);
}
grpc::ServerUnaryReactor* RemeshService::Resume(grpc::CallbackServerContext* ctx,
                                                const v1::EditRequest* r,
                                                v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::Resume, 0, nullptr, response);
}
grpc::ServerUnaryReactor* RemeshService::Step(grpc::CallbackServerContext* ctx,
                                              const v1::StepRequest* r,
                                              v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::Step, r->count(), nullptr, response);
}
grpc::ServerUnaryReactor* RemeshService::Cancel(grpc::CallbackServerContext* ctx,
                                                const v1::EditRequest* r,
                                                v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::Cancel, 0, nullptr, response);
}
grpc::ServerUnaryReactor* RemeshService::CloseSession(grpc::CallbackServerContext* ctx,
                                                      const v1::EditRequest* r,
                                                      v1::EditResponse* response) {
  return edit(ctx, r->session(), r->seq(), EditKind::Close, 0, nullptr, response);
}

grpc::ServerUnaryReactor* RemeshService::GetSnapshot(grpc::CallbackServerContext* ctx,
                                                     const v1::SnapshotRequest* request,
                                                     v1::SnapshotResponse* response) {
  return snapshot(ctx, request, response, false);
}

grpc::ServerUnaryReactor* RemeshService::GetResult(grpc::CallbackServerContext* ctx,
                                                   const v1::SnapshotRequest* request,
                                                   v1::SnapshotResponse* response) {
  return snapshot(ctx, request, response, true);
}

grpc::ServerUnaryReactor* RemeshService::snapshot(grpc::CallbackServerContext* ctx,
                                                  const v1::SnapshotRequest* request,
                                                  v1::SnapshotResponse* response,
                                                  bool require_done) {
  auto* reactor = ctx->DefaultReactor();
  std::shared_ptr<Session> s;
  if (Status st = find(request->session(), &s); !st.ok()) {
    reactor->Finish(st);
    return reactor;
  }
  if (require_done) {
    std::lock_guard lock(s->m);
    if (s->state == v1::SESSION_STATE_RUNNING || s->state == v1::SESSION_STATE_PAUSED) {
      reactor->Finish(Status(StatusCode::FAILED_PRECONDITION,
                             "job is " + state_name(s->state) + " at iteration " +
                                 std::to_string(s->published->header.iteration()) + " of " +
                                 std::to_string(s->cap)));
      return reactor;
    }
  }
  const auto format = request->format();
  pool_->post([s, format, response, reactor] {
    try {
      Mesh result;
      int iteration = 0;
      {
        std::lock_guard elock(s->engine_m);
        result = s->engine->result();
        iteration = static_cast<int>(s->iteration());
      }
      std::string data;
      if (format == v1::SNAPSHOT_FORMAT_OBJ) {
        data = write_mesh_to_memory(result, "obj");
      } else if (format == v1::SNAPSHOT_FORMAT_PLY) {
        WriteOptions w;
        w.binary = true;
        data = write_mesh_to_memory(result, "ply", w);
      } else if (format == v1::SNAPSHOT_FORMAT_DRACO) {
        wire::Geometry g;
        for (auto v : result.vertices()) {
          const auto& p = result.point(v);
          g.positions.push_back(s->quant.dequantize(s->quant.quantize(p[0], p[1], p[2])));
        }
        for (auto f : result.faces()) {
          wire::Tri t{};
          int k = 0;
          for (auto v : result.fv_range(f)) t[k++] = static_cast<std::uint32_t>(v.idx());
          g.faces.push_back(t);
        }
        data = wire::encode(g, s->quant);
      } else {
        reactor->Finish(Status(StatusCode::INVALID_ARGUMENT, "unknown snapshot format"));
        return;
      }
      response->set_data(std::move(data));
      response->set_iteration(static_cast<std::uint32_t>(iteration));
      response->set_num_vertices(static_cast<std::uint32_t>(result.n_vertices()));
      response->set_num_faces(static_cast<std::uint32_t>(result.n_faces()));
      reactor->Finish(Status::OK);
    } catch (const std::exception& e) {
      reactor->Finish(Status(StatusCode::INTERNAL, e.what()));
    }
  });
  return reactor;
}

}  // namespace dynremesh::service
