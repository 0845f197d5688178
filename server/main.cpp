// `dynremesh-server --listen ADDR`: the dynremesh.v1.Remesh gRPC service (plus grpc.health.v1 and
// server reflection). Every limit flag falls back to an environment variable.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <iostream>
#include <thread>

#include "server/server.h"

namespace {
std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  using namespace dynremesh::service;
  CLI::App app{"dynremesh-server: remeshing sessions over gRPC (dynremesh.v1.Remesh)"};
  std::string listen = "127.0.0.1:50051";
  std::string log_level = "info";
  ServiceOptions o;
  app.add_option("--listen", listen, "Address to listen on (host:port; port 0 picks one)")
      ->envname("DYNREMESH_LISTEN")
      ->capture_default_str();
  app.add_option("--max-sessions", o.max_sessions, "Most sessions held at once")
      ->envname("DYNREMESH_MAX_SESSIONS")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-faces", o.max_faces,
                 "Most faces of an input mesh, or of a session's mesh while remeshing")
      ->envname("DYNREMESH_MAX_FACES")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--max-upload-bytes", o.max_upload_bytes, "Largest mesh upload")
      ->envname("DYNREMESH_MAX_UPLOAD_BYTES")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--idle-timeout", o.idle_timeout_seconds,
                 "Seconds after which an unattached, untouched, idle session is closed")
      ->envname("DYNREMESH_IDLE_TIMEOUT")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--workers", o.workers, "Worker threads for iterations and encoding")
      ->envname("DYNREMESH_WORKERS")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  app.add_option("--heartbeat", o.heartbeat_seconds, "Heartbeat period of idle streams (<= 10 s)")
      ->envname("DYNREMESH_HEARTBEAT")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str();
  o.checkpoint_dir = "./dynremesh-checkpoints";
  o.metrics_listen = "127.0.0.1:9464";
  app.add_option("--metrics-listen", o.metrics_listen,
                 "Prometheus metrics endpoint host:port (GET /metrics; empty: none)")
      ->envname("DYNREMESH_METRICS_LISTEN")
      ->capture_default_str();
  app.add_option("--checkpoint-dir", o.checkpoint_dir,
                 "Folder of session checkpoints, restored at start (empty: no checkpoints)")
      ->envname("DYNREMESH_CHECKPOINT_DIR")
      ->capture_default_str();
  app.add_option("--checkpoint-every", o.checkpoint_every,
                 "Iterations between checkpoints of a running session (also written when a "
                 "session comes to rest, at creation and at shutdown)")
      ->envname("DYNREMESH_CHECKPOINT_EVERY")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--tls-cert", o.tls_cert_file, "TLS certificate chain (PEM); with --tls-key")
      ->envname("DYNREMESH_TLS_CERT");
  app.add_option("--tls-key", o.tls_key_file, "TLS private key (PEM); with --tls-cert")
      ->envname("DYNREMESH_TLS_KEY");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|off")
      ->envname("DYNREMESH_LOG_LEVEL")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  spdlog::set_default_logger(spdlog::stderr_color_mt("dynremesh-server"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  try {
    Server server(listen, o);
    spdlog::info("listening on {}", server.address());
    if (server.metrics_port()) {
      std::cout << "metrics on " << o.metrics_listen.substr(0, o.metrics_listen.rfind(':')) << ":"
                << server.metrics_port() << std::endl;
      spdlog::info("metrics on http://{}:{}/metrics",
                   o.metrics_listen.substr(0, o.metrics_listen.rfind(':')), server.metrics_port());
    }
    std::cout << "listening on " << server.address() << std::endl;
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    spdlog::info("shutting down");
    server.shutdown(2.0);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  return 0;
}
