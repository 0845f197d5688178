#pragma once
// A blocking client of dynremesh.v1.Remesh: session calls with automatic edit sequence numbers,
// and an Attach stream that feeds a Replica.
#include <grpcpp/grpcpp.h>

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "client/replica.h"
#include "dynremesh/v1/remesh.grpc.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"

namespace dynremesh::client {

// A failed call, with its gRPC status.
class RpcError : public std::runtime_error {
 public:
  RpcError(const std::string& what, grpc::Status status)
      : std::runtime_error(what + ": " + status.error_message()), status_(std::move(status)) {}
  grpc::StatusCode code() const { return status_.error_code(); }
  const grpc::Status& status() const { return status_; }

 private:
  grpc::Status status_;
};

// grpc.health.v1 Check of `service` ("" = the whole server). Throws RpcError.
grpc::health::v1::HealthCheckResponse::ServingStatus check_health(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& service = "",
    double deadline_seconds = 5);

class RemeshClient {
 public:
  explicit RemeshClient(std::shared_ptr<grpc::Channel> channel);
  // Plaintext, or TLS checked against the CA certificates `tls_ca_pem` (PEM text) when given.
  static std::shared_ptr<grpc::Channel> connect(const std::string& address,
                                                const std::string& tls_ca_pem = "");

  // Uploads `bytes` in chunks of `chunk_bytes`. Throws RpcError.
  v1::CreateSessionResponse create_session(const std::string& bytes,
                                           const v1::SessionParams& params,
                                           std::size_t chunk_bytes = 1 << 20);
  // Batch: uploads and starts a job (a session that runs to its cap at once). Throws RpcError.
  v1::CreateSessionResponse submit_job(const std::string& bytes, const v1::SessionParams& params,
                                       std::size_t chunk_bytes = 1 << 20);
  // The job's result; throws RpcError (FAILED_PRECONDITION while it runs).
  v1::SnapshotResponse result(v1::SnapshotFormat format);

  // Uses this session for the calls below.
  void use(const std::string& session_id, const std::string& token);
  const v1::SessionRef& session() const { return ref_; }

  // Edits; each takes the next sequence number (returned in the response). Throw RpcError.
  v1::EditResponse set_targets(const v1::Targets& targets);
  v1::EditResponse step(std::uint32_t count);
  v1::EditResponse pause();
  v1::EditResponse resume();
  v1::EditResponse cancel();
  v1::EditResponse close();
  // EditSkeleton: `remove` first, then `add` (D vertex indices).
  v1::EditResponse edit_skeleton(const v1::SkeletonElements& add,
                                 const v1::SkeletonElements& remove);
  // SetRegion; a Region without a shape lifts the restriction.
  v1::EditResponse set_region(const v1::Region& region);
  // TransformHandle: `transform` is 16 values, row-major.
  v1::EditResponse transform_handle(const std::vector<std::uint32_t>& roi,
                                    const std::vector<std::uint32_t>& handle,
                                    const std::vector<double>& transform,
                                    v1::FairingEnergy energy = v1::FAIRING_ENERGY_THIN_PLATE);
  v1::SnapshotResponse snapshot(v1::SnapshotFormat format);
  std::uint64_t last_seq() const { return seq_; }
  void set_next_seq(std::uint64_t next) { seq_ = next - 1; }

  // An Attach stream. read() returns false at the end; finish() then gives the status.
  class Stream {
   public:
    bool read(v1::Frame* frame) { return reader_->Read(frame); }
    grpc::Status finish() { return reader_->Finish(); }
    void cancel() { ctx_.TryCancel(); }

   private:
    friend class RemeshClient;
    grpc::ClientContext ctx_;
    std::unique_ptr<grpc::ClientReader<v1::Frame>> reader_;
  };
  // `deadline_seconds` > 0 bounds the whole stream (a guard against hangs).
  std::unique_ptr<Stream> attach(double deadline_seconds = 0);
  // A WatchJob stream (frames without geometry; ends at a final state).
  std::unique_ptr<Stream> watch_job(double deadline_seconds = 0);

  v1::Remesh::Stub& stub() { return *stub_; }

 private:
  v1::CreateSessionResponse upload(bool job, const std::string& bytes,
                                   const v1::SessionParams& params, std::size_t chunk_bytes);
  std::unique_ptr<Stream> stream(bool geometry, double deadline_seconds);
  template <class Req>
  v1::EditResponse call(const char* what,
                        grpc::Status (v1::Remesh::Stub::*method)(grpc::ClientContext*, const Req&,
                                                                 v1::EditResponse*),
                        Req req);
  std::unique_ptr<v1::Remesh::Stub> stub_;
  v1::SessionRef ref_;
  std::uint64_t seq_ = 0;
};

}  // namespace dynremesh::client
