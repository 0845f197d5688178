#include "server/metrics.h"

#include <prometheus/exposer.h>

#include <stdexcept>

namespace dynremesh::service {

namespace {
int kind_index(v1::Frame::Kind kind) {
  switch (kind) {
    case v1::Frame::KIND_KEYFRAME:
      return 0;
    case v1::Frame::KIND_DELTA:
      return 1;
    default:
      return 2;
  }
}
}  // namespace

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()) {
  sessions_ = &prometheus::BuildGauge()
                   .Name("dynremesh_sessions")
                   .Help("Sessions held by the server")
                   .Register(*registry_)
                   .Add({});
  iterations_ = &prometheus::BuildCounter()
                     .Name("dynremesh_iterations_total")
                     .Help("Engine iterations run, all sessions")
                     .Register(*registry_)
                     .Add({});
  auto& frames = prometheus::BuildCounter()
                     .Name("dynremesh_frames_total")
                     .Help("Frames handed to gRPC, by kind")
                     .Register(*registry_);
  auto& bytes = prometheus::BuildCounter()
                    .Name("dynremesh_frame_bytes_total")
                    .Help("Serialized bytes of the frames handed to gRPC, by kind")
                    .Register(*registry_);
  const char* kinds[3] = {"keyframe", "delta", "heartbeat"};
  for (int k = 0; k < 3; ++k) {
    frames_[k] = &frames.Add({{"kind", kinds[k]}});
    bytes_[k] = &bytes.Add({{"kind", kinds[k]}});
  }
  latency_ =
      &prometheus::BuildHistogram()
           .Name("dynremesh_edit_to_frame_seconds")
           .Help("From an edit's arrival to the first frame that carries its seq")
           .Register(*registry_)
           .Add({}, prometheus::Histogram::BucketBoundaries{0.001, 0.0025, 0.005, 0.01, 0.025, 0.05,
                                                            0.1, 0.25, 0.5, 1, 2.5, 5, 10});
  auto& ckpt = prometheus::BuildCounter()
                   .Name("dynremesh_checkpoint_writes_total")
                   .Help("Session checkpoint writes, by result")
                   .Register(*registry_);
  checkpoints_ok_ = &ckpt.Add({{"result", "ok"}});
  checkpoints_failed_ = &ckpt.Add({{"result", "error"}});
}

void Metrics::add_frame(v1::Frame::Kind kind, std::size_t n) {
  const int k = kind_index(kind);
  frames_[k]->Increment();
  bytes_[k]->Increment(static_cast<double>(n));
}

MetricsEndpoint::MetricsEndpoint(const std::string& address,
                                 const std::shared_ptr<prometheus::Registry>& r) {
  try {
    exposer_ = std::make_unique<prometheus::Exposer>(address, 1);
  } catch (const std::exception& e) {
    throw std::runtime_error("cannot listen for metrics on " + address + ": " + e.what());
  }
  exposer_->RegisterCollectable(r);
  const auto ports = exposer_->GetListeningPorts();
  port_ = ports.empty() ? 0 : ports.front();
}

MetricsEndpoint::~MetricsEndpoint() = default;

}  // namespace dynremesh::service
