#pragma once
// The dynremesh.v1.Remesh service (gRPC callback API). Sessions hold a Remesher; iterations,
// uploads, snapshots and frame encoding run on a small worker pool, never on gRPC threads. Every
// Attach stream is a subscriber with its own view (delta.h) and at most one write in flight.
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "dynremesh/v1/remesh.grpc.pb.h"
#include "server/checkpoint.h"
#include "server/engine_params.h"
#include "server/metrics.h"
#include "server/session.h"

namespace dynremesh {
class Remesher;
}

namespace dynremesh::service {

struct ServiceOptions {
  std::size_t max_sessions = 16;
  std::size_t max_faces = 2'000'000;          // input faces, and faces during remeshing
  std::size_t max_upload_bytes = 256u << 20;  // per CreateSession
  double idle_timeout_seconds = 600;          // unattached and untouched sessions are closed
  int workers = 2;               // iteration threads; as many again encode frames and publish edits
  double heartbeat_seconds = 5;  // idle Attach streams get a heartbeat this often (<= 10)
  std::uint32_t default_iterations = 20;
  std::uint32_t max_iterations = 100'000;
  // Session checkpoints (server/checkpoint.h): one file per session in this folder, restored at
  // start. Empty: no checkpoints (dynremesh-server's default is ./dynremesh-checkpoints).
  std::string checkpoint_dir;
  std::uint32_t checkpoint_every = 10;  // iterations between checkpoints of a running session
  // Active-set sessions created here check M whole with a probe first (ActiveSetParams::probe,
  // the default); false: with a full step, as before (the service benchmark's comparison).
  // Restored sessions use the default.
  bool active_set_probe = true;
  // Sessions created here relax in vertex classes (RemeshParams::relax_in_classes), each class
  // planned on the machine's threads; false (the default): in vertex order, as before. Measured
  // on the 100k-face session (server/README.md): class order costs about a quarter more on one
  // thread (consecutive vertices of a class share no ring, so no cached data), and the second
  // core of this shared machine did not win it back. Restored sessions use the default. Either
  // way the probe's questions run on the machine's threads (RemeshParams::threads 0).
  bool relax_in_classes = false;
  // Sessions created here relax each step's sweep in this many parts of M at once
  // (RemeshParams::relax_parts, core/relaxation_parts.h), on the machine's threads; 0 or 1: in
  // vertex order. Measured on the 100k-face session (server/README.md): two parts relax 1.6-1.8x
  // as fast as vertex order on this 2-core machine. Restored sessions use kSessionRelaxParts.
  int relax_parts = kSessionRelaxParts;
  // Prometheus endpoint (server/metrics.h) "host:port"; empty: none (dynremesh-server's default
  // is 127.0.0.1:9464). Used by Server.
  std::string metrics_listen;
  // TLS: PEM certificate chain and private key files; both empty: plaintext. Used by Server.
  std::string tls_cert_file, tls_key_file;
};

class Session;
class WorkerPool;

class RemeshService final : public v1::Remesh::CallbackService {
 public:
  explicit RemeshService(ServiceOptions options);
  ~RemeshService() override;

  // Stops the background threads (call after grpc::Server::Shutdown()).
  void stop();

  // Graceful shutdown, first part: no new sessions or iterations; waits (until `deadline`) for
  // running iterations, then sends every subscriber a final frame and ends its stream with
  // UNAVAILABLE.
  void drain(std::chrono::system_clock::time_point deadline);
  bool draining() const { return draining_; }
  // Writes every session's checkpoint now (after drain(), at shutdown).
  void checkpoint_all();
  // Writes one session's checkpoint (no-op without a checkpoint folder); errors are logged.
  void write_checkpoint(const std::shared_ptr<Session>& s);
  // The same in two halves: the state taken (with the engine held; none without a checkpoint
  // folder or after the session's deletion), then encoded and written, unless a later capture
  // was written already.
  struct CapturedCheckpoint {
    std::shared_ptr<const CheckpointData> data;
    std::uint64_t number = 0;  // Session::checkpoint_captured when taken
    double capture_ms = 0;
  };
  std::optional<CapturedCheckpoint> capture_checkpoint(const std::shared_ptr<Session>& s);
  void store_checkpoint(const std::shared_ptr<Session>& s, const CapturedCheckpoint& c);
  // The file of a session's checkpoint.
  std::string checkpoint_path(const std::string& session_id) const;

  // For tests and tools: runs `fn` on the session's engine while no iteration runs. False when
  // the session does not exist.
  bool inspect(const std::string& session_id, const std::function<void(const Remesher&)>& fn);
  std::size_t num_sessions() const;
  const ServiceOptions& options() const { return options_; }

  grpc::ServerReadReactor<v1::CreateSessionChunk>* CreateSession(
      grpc::CallbackServerContext* ctx, v1::CreateSessionResponse* response) override;
  grpc::ServerWriteReactor<v1::Frame>* Attach(grpc::CallbackServerContext* ctx,
                                              const v1::AttachRequest* request) override;
  grpc::ServerUnaryReactor* SetTargets(grpc::CallbackServerContext* ctx,
                                       const v1::SetTargetsRequest* request,
                                       v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* EditSkeleton(grpc::CallbackServerContext* ctx,
                                         const v1::EditSkeletonRequest* request,
                                         v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* SetRegion(grpc::CallbackServerContext* ctx,
                                      const v1::SetRegionRequest* request,
                                      v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* TransformHandle(grpc::CallbackServerContext* ctx,
                                            const v1::TransformHandleRequest* request,
                                            v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* Pause(grpc::CallbackServerContext* ctx, const v1::EditRequest* request,
                                  v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* Resume(grpc::CallbackServerContext* ctx, const v1::EditRequest* request,
                                   v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* Step(grpc::CallbackServerContext* ctx, const v1::StepRequest* request,
                                 v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* Cancel(grpc::CallbackServerContext* ctx, const v1::EditRequest* request,
                                   v1::EditResponse* response) override;
  grpc::ServerUnaryReactor* GetSnapshot(grpc::CallbackServerContext* ctx,
                                        const v1::SnapshotRequest* request,
                                        v1::SnapshotResponse* response) override;
  grpc::ServerUnaryReactor* CloseSession(grpc::CallbackServerContext* ctx,
                                         const v1::EditRequest* request,
                                         v1::EditResponse* response) override;

  grpc::ServerReadReactor<v1::CreateSessionChunk>* SubmitJob(
      grpc::CallbackServerContext* ctx, v1::CreateSessionResponse* response) override;
  grpc::ServerWriteReactor<v1::Frame>* WatchJob(grpc::CallbackServerContext* ctx,
                                                const v1::AttachRequest* request) override;
  grpc::ServerUnaryReactor* GetResult(grpc::CallbackServerContext* ctx,
                                      const v1::SnapshotRequest* request,
                                      v1::SnapshotResponse* response) override;

  // Internal (used by the reactors). With `start`, the session runs to its cap at once (a job).
  grpc::Status create_session(const v1::SessionParams& params, std::string bytes, bool start,
                              v1::CreateSessionResponse* response);
  grpc::Status find(const v1::SessionRef& ref, std::shared_ptr<Session>* out) const;
  WorkerPool& pool() { return *pool_; }
  // Frame encoding and edit publication: their own threads, so that an edit's frame never waits
  // behind other sessions' iterations.
  WorkerPool& frame_pool() { return *frame_pool_; }
  Metrics& metrics() { return metrics_; }

 private:
  enum class EditKind { Pause, Resume, Step, Cancel, Close, SetTargets, Structural };
  // EditSkeleton, SetRegion, TransformHandle: validated on arrival, queued for the engine.
  struct StructuralRequest {
    PendingEdit::Kind kind;
    const google::protobuf::Message* request;
  };
  grpc::ServerUnaryReactor* edit(grpc::CallbackServerContext* ctx, const v1::SessionRef& ref,
                                 std::uint64_t seq, EditKind kind, std::uint32_t count,
                                 const v1::Targets* targets, v1::EditResponse* response,
                                 const StructuralRequest* structural = nullptr);
  void ticker();
  void restore_checkpoints();
  void restore_checkpoint(const std::string& path);
  void delete_checkpoint(const std::shared_ptr<Session>& s);
  void forget(const std::shared_ptr<Session>& s);
  grpc::ServerWriteReactor<v1::Frame>* subscribe(const v1::AttachRequest* request, bool geometry);
  grpc::ServerUnaryReactor* snapshot(grpc::CallbackServerContext* ctx,
                                     const v1::SnapshotRequest* request,
                                     v1::SnapshotResponse* response, bool require_done);

  ServiceOptions options_;
  Metrics metrics_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<WorkerPool> frame_pool_;
  mutable std::mutex sessions_m_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::size_t reserved_ = 0;  // sessions being created
  std::mutex tick_m_;
  std::condition_variable tick_cv_;
  bool stopping_ = false;
  std::thread ticker_;
  std::atomic<bool> draining_{false};
};

}  // namespace dynremesh::service
