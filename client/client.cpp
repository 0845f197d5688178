#include "client/client.h"

#include <algorithm>
#include <chrono>

namespace dynremesh::client {

grpc::health::v1::HealthCheckResponse::ServingStatus check_health(
    const std::shared_ptr<grpc::Channel>& channel, const std::string& service,
    double deadline_seconds) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() +
                   std::chrono::milliseconds(static_cast<long>(deadline_seconds * 1000)));
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  grpc::Status st = stub->Check(&ctx, req, &resp);
  if (!st.ok()) throw RpcError("Health.Check", st);
  return resp.status();
}

RemeshClient::RemeshClient(std::shared_ptr<grpc::Channel> channel)
    : stub_(v1::Remesh::NewStub(std::move(channel))) {}

std::shared_ptr<grpc::Channel> RemeshClient::connect(const std::string& address,
                                                     const std::string& tls_ca_pem) {
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  std::shared_ptr<grpc::ChannelCredentials> creds = grpc::InsecureChannelCredentials();
  if (!tls_ca_pem.empty()) {
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = tls_ca_pem;
    creds = grpc::SslCredentials(ssl);
  }
  return grpc::CreateCustomChannel(address, creds, args);
}

v1::CreateSessionResponse RemeshClient::create_session(const std::string& bytes,
                                                       const v1::SessionParams& params,
                                                       std::size_t chunk_bytes) {
  return upload(false, bytes, params, chunk_bytes);
}

v1::CreateSessionResponse RemeshClient::submit_job(const std::string& bytes,
                                                   const v1::SessionParams& params,
                                                   std::size_t chunk_bytes) {
  return upload(true, bytes, params, chunk_bytes);
}

v1::CreateSessionResponse RemeshClient::upload(bool job, const std::string& bytes,
                                               const v1::SessionParams& params,
                                               std::size_t chunk_bytes) {
  grpc::ClientContext ctx;
  v1::CreateSessionResponse response;
  auto writer = job ? stub_->SubmitJob(&ctx, &response) : stub_->CreateSession(&ctx, &response);
  chunk_bytes = std::max<std::size_t>(chunk_bytes, 1);
  std::size_t offset = 0;
  bool first = true;
  while (first || offset < bytes.size()) {
    v1::CreateSessionChunk chunk;
    if (first) *chunk.mutable_params() = params;
    const std::size_t n = std::min(chunk_bytes, bytes.size() - offset);
    chunk.set_data(bytes.substr(offset, n));
    offset += n;
    first = false;
    if (!writer->Write(chunk)) break;  // the server finished early; Finish() says why
  }
  writer->WritesDone();
  grpc::Status st = writer->Finish();
  if (!st.ok()) throw RpcError(job ? "SubmitJob" : "CreateSession", st);
  use(response.session_id(), response.token());
  return response;
}

void RemeshClient::use(const std::string& session_id, const std::string& token) {
  ref_.set_session_id(session_id);
  ref_.set_token(token);
}

template <class Req>
v1::EditResponse RemeshClient::call(const char* what,
                                    grpc::Status (v1::Remesh::Stub::*method)(grpc::ClientContext*,
                                                                             const Req&,
                                                                             v1::EditResponse*),
                                    Req req) {
  grpc::ClientContext ctx;
  v1::EditResponse response;
  grpc::Status st = ((*stub_).*method)(&ctx, req, &response);
  if (!st.ok()) throw RpcError(what, st);
  return response;
}

v1::EditResponse RemeshClient::set_targets(const v1::Targets& targets) {
  v1::SetTargetsRequest r;
  *r.mutable_session() = ref_;
  r.set_seq(++seq_);
  *r.mutable_targets() = targets;
  return call("SetTargets", &v1::Remesh::Stub::SetTargets, r);
}

v1::EditResponse RemeshClient::step(std::uint32_t count) {
  v1::StepRequest r;
  *r.mutable_session() = ref_;
  r.set_seq(++seq_);
  r.set_count(count);
  return call("Step", &v1::Remesh::Stub::Step, r);
}

v1::EditResponse RemeshClient::edit_skeleton(const v1::SkeletonElements& add,
                                             const v1::SkeletonElements& remove) {
  v1::EditSkeletonRequest r;
  *r.mutable_session() = ref_;
  r.set_seq(++seq_);
  *r.mutable_add() = add;
  *r.mutable_remove() = remove;
  return call("EditSkeleton", &v1::Remesh::Stub::EditSkeleton, r);
}

v1::EditResponse RemeshClient::set_region(const v1::Region& region) {
  v1::SetRegionRequest r;
  *r.mutable_session() = ref_;
  r.set_seq(++seq_);
  *r.mutable_region() = region;
  return call("SetRegion", &v1::Remesh::Stub::SetRegion, r);
}

v1::EditResponse RemeshClient::transform_handle(const std::vector<std::uint32_t>& roi,
                                                const std::vector<std::uint32_t>& handle,
                                                const std::vector<double>& transform,
                                                v1::FairingEnergy energy) {
  v1::TransformHandleRequest r;
  *r.mutable_session() = ref_;
  r.set_seq(++seq_);
  r.mutable_roi()->Add(roi.begin(), roi.end());
  r.mutable_handle()->Add(handle.begin(), handle.end());
  r.mutable_transform()->Add(transform.begin(), transform.end());
  r.set_energy(energy);
  return call("TransformHandle", &v1::Remesh::Stub::TransformHandle, r);
}

#define DYNREMESH_PLAIN_EDIT(fn, Rpc)             \
  v1::EditResponse RemeshClient::fn() {           \
    v1::EditRequest r;                            \
    *r.mutable_session() = ref_;                  \
    r.set_seq(++seq_);                            \
    return call(#Rpc, &v1::Remesh::Stub::Rpc, r); \
  }
DYNREMESH_PLAIN_EDIT(pause, Pause)
DYNREMESH_PLAIN_EDIT(resume, Resume)
DYNREMESH_PLAIN_EDIT(cancel, Cancel)
DYNREMESH_PLAIN_EDIT(close, CloseSession)
#undef DYNREMESH_PLAIN_EDIT

v1::SnapshotResponse RemeshClient::snapshot(v1::SnapshotFormat format) {
  grpc::ClientContext ctx;
  v1::SnapshotRequest r;
  *r.mutable_session() = ref_;
  r.set_format(format);
  v1::SnapshotResponse response;
  grpc::Status st = stub_->GetSnapshot(&ctx, r, &response);
  if (!st.ok()) throw RpcError("GetSnapshot", st);
  return response;
}

v1::SnapshotResponse RemeshClient::result(v1::SnapshotFormat format) {
  grpc::ClientContext ctx;
  v1::SnapshotRequest r;
  *r.mutable_session() = ref_;
  r.set_format(format);
  v1::SnapshotResponse response;
  grpc::Status st = stub_->GetResult(&ctx, r, &response);
  if (!st.ok()) throw RpcError("GetResult", st);
  return response;
}

std::unique_ptr<RemeshClient::Stream> RemeshClient::attach(double deadline_seconds) {
  return stream(true, deadline_seconds);
}

std::unique_ptr<RemeshClient::Stream> RemeshClient::watch_job(double deadline_seconds) {
  return stream(false, deadline_seconds);
}

std::unique_ptr<RemeshClient::Stream> RemeshClient::stream(bool geometry, double deadline_seconds) {
  auto s = std::make_unique<Stream>();
  if (deadline_seconds > 0)
    s->ctx_.set_deadline(std::chrono::system_clock::now() +
                         std::chrono::milliseconds(static_cast<long>(deadline_seconds * 1000)));
  v1::AttachRequest r;
  *r.mutable_session() = ref_;
  s->reader_ = geometry ? stub_->Attach(&s->ctx_, r) : stub_->WatchJob(&s->ctx_, r);
  return s;
}

}  // namespace dynremesh::client
