#pragma once
// `dynremesh-client loadtest`: N concurrent sessions on one mesh, each running (Resume) and edited
// (SetTargets) every few hundred milliseconds, for a fixed duration. Measures what a user of the
// service feels: iterations/s and frame bytes/s over all sessions, and the latency from sending
// an edit to the first frame whose last_applied_seq reflects it.
#include <cstdint>
#include <string>
#include <vector>

namespace dynremesh::client {

struct LoadtestOptions {
  std::string server;
  std::string tls_ca_pem;  // TLS with these CA certificates (PEM text); empty: plaintext
  int sessions = 4;
  double duration_seconds = 10;
  std::string mesh_bytes, mesh_format = "off", mesh_name = "bracket.off";
  double target_edge_rel = 0.5;
  double edit_interval_seconds = 0.25;  // per session
  // After every session is up (created, attached, past its first two iterations), before the
  // measuring window opens.
  double warmup_seconds = 1;
  bool apply_frames = false;  // decode every frame into a replica (checks, costs CPU)
};

struct LoadtestReport {
  int sessions_requested = 0, sessions_held = 0;
  double seconds = 0;
  std::uint64_t iterations = 0, frames = 0, frame_bytes = 0, keyframe_bytes = 0;
  std::uint64_t edits_sent = 0, edits_unanswered = 0, errors = 0;
  std::vector<double> latencies;      // seconds, one per answered edit
  std::vector<std::string> messages;  // the first few errors
  // Nearest-rank percentile of the latencies in seconds (0 when there are none).
  double percentile(double p) const;
};

LoadtestReport run_loadtest(const LoadtestOptions& options);
void print_report(const LoadtestReport& r);

}  // namespace dynremesh::client
