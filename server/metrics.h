#pragma once
// Prometheus metrics of the service (prometheus-cpp). The service updates them; Server exposes
// the registry over HTTP on its own port (--metrics-listen).
//
//   dynremesh_sessions                          gauge    sessions held
//   dynremesh_iterations_total                  counter  engine iterations (rate() = iterations/s)
//   dynremesh_frames_total{kind}                counter  frames handed to gRPC, by kind
//   dynremesh_frame_bytes_total{kind}           counter  their serialized bytes
//   dynremesh_edit_to_frame_seconds             histogram from an edit's arrival to the first
//                                                        frame (delta or heartbeat) carrying its
//                                                        seq
//   dynremesh_checkpoint_writes_total{result}   counter  checkpoint writes, ok or error
#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <memory>

#include "dynremesh/v1/remesh.pb.h"

namespace prometheus {
class Exposer;
}

namespace dynremesh::service {

class Metrics {
 public:
  Metrics();
  const std::shared_ptr<prometheus::Registry>& registry() const { return registry_; }

  void set_sessions(std::size_t n) { sessions_->Set(static_cast<double>(n)); }
  void add_iteration() { iterations_->Increment(); }
  void add_frame(v1::Frame::Kind kind, std::size_t bytes);
  void observe_edit_to_frame(double seconds) { latency_->Observe(seconds); }
  void add_checkpoint(bool ok) { (ok ? checkpoints_ok_ : checkpoints_failed_)->Increment(); }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Gauge* sessions_;
  prometheus::Counter* iterations_;
  prometheus::Counter* frames_[3];
  prometheus::Counter* bytes_[3];
  prometheus::Histogram* latency_;
  prometheus::Counter *checkpoints_ok_, *checkpoints_failed_;
};

// The HTTP endpoint (GET /metrics) on `address` ("host:port"; port 0 picks one).
class MetricsEndpoint {
 public:
  // Throws std::runtime_error naming the address when it cannot listen.
  MetricsEndpoint(const std::string& address, const std::shared_ptr<prometheus::Registry>& r);
  ~MetricsEndpoint();
  int port() const { return port_; }

 private:
  std::unique_ptr<prometheus::Exposer> exposer_;
  int port_ = 0;
};

}  // namespace dynremesh::service
