// `dynremesh-client`: remesh a file on a dynremesh server, watch or edit a session, load-test.
// Exit codes: 0 ok, 2 bad input, usage or a refused call (INVALID_ARGUMENT, NOT_FOUND,
// PERMISSION_DENIED, RESOURCE_EXHAUSTED, FAILED_PRECONDITION), 1 other failures.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "client/client.h"
#include "client/edit_options.h"
#include "client/loadtest.h"
#include "client/session_options.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/sample_part.h"

namespace {

using namespace dynremesh;
using namespace dynremesh::client;

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string g_tls_ca_file;  // --tls-ca: TLS with these CA certificates; empty: plaintext

std::string tls_ca_pem() { return g_tls_ca_file.empty() ? "" : read_file(g_tls_ca_file); }

std::shared_ptr<grpc::Channel> channel(const std::string& server) {
  return RemeshClient::connect(server, tls_ca_pem());
}

// " H 0.123% @12": the sampled Hausdorff estimate and the iteration it was measured at (empty
// before the first measurement).
std::string distance_text(const v1::Frame& f) {
  if (!f.has_distance()) return "";
  char text[64];
  std::snprintf(text, sizeof text, "  H %.3f%% @%u", 100.0 * f.distance().hausdorff_relative(),
                f.distance().iteration());
  return text;
}

void print_frame(const v1::Frame& f, std::size_t bytes) {
  std::printf(
      "frame %llu %-9s it %3u seq %llu  %6u V %6u F  minangle %5.1f  Q %.3f  val6 %5.1f%%%s"
      "  %zu bytes (mesh %zu: %d faces, moved %zu: %u)  %s\n",
      static_cast<unsigned long long>(f.frame_number()),
      f.kind() == v1::Frame::KIND_KEYFRAME ? "keyframe"
      : f.kind() == v1::Frame::KIND_DELTA  ? "delta"
                                           : "heartbeat",
      f.iteration(), static_cast<unsigned long long>(f.last_applied_seq()), f.num_vertices(),
      f.num_faces(), f.quality().min_angle(), f.quality().mean_quality(),
      f.quality().percent_valence_6(), distance_text(f).c_str(), bytes,
      f.patch().faces_draco().size(), f.patch().face_id_deltas_size(),
      f.patch().moved_draco().size(), f.patch().num_moved(),
      v1::SessionState_Name(f.state()).c_str() + std::strlen("SESSION_STATE_"));
  if (!f.message().empty()) std::printf("  note: %s\n", f.message().c_str());
  std::fflush(stdout);
}

bool terminal(v1::SessionState s) {
  return s == v1::SESSION_STATE_FINISHED || s == v1::SESSION_STATE_CANCELLED ||
         s == v1::SESSION_STATE_FAILED || s == v1::SESSION_STATE_CLOSED;
}

int run_remesh(const std::string& server, const std::string& in, const std::string& out,
               const RemeshFlags& flags, bool quiet) {
  const std::string out_format = format_from_path(out);
  if (out_format != "obj" && out_format != "off" && out_format != "ply")
    throw InputError(out + ": output format must be .obj, .off or .ply");
  const v1::SessionParams params = session_params(in, flags);

  RemeshClient client(channel(server));
  const auto t0 = std::chrono::steady_clock::now();
  const auto created = client.create_session(read_file(in), params);
  if (!quiet)
    std::printf("session %s: %u vertices, %u faces, band %.6g..%.6g, cap %u\n",
                created.session_id().c_str(), created.num_vertices(), created.num_faces(),
                created.eps_min(), created.eps_max(), created.iterations());
  auto stream = client.attach();
  const auto step = client.step(created.iterations());
  Replica replica;
  v1::Frame frame;
  std::size_t frames = 0, bytes = 0;
  bool done = false;
  while (!done && stream->read(&frame)) {
    const std::size_t n = frame.ByteSizeLong();
    replica.apply(frame);
    ++frames;
    bytes += n;
    if (!quiet && frame.kind() != v1::Frame::KIND_HEARTBEAT) print_frame(frame, n);
    if (frame.state() == v1::SESSION_STATE_FAILED)
      throw std::runtime_error("session failed: " + frame.message());
    done = frame.last_applied_seq() >= step.seq() && (frame.iteration() >= created.iterations() ||
                                                      frame.state() != v1::SESSION_STATE_RUNNING);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_mesh(replica.to_mesh(), out);
  client.close();
  stream->cancel();
  stream->finish();
  if (!quiet)
    std::printf(
        "wrote %s: %zu vertices, %zu faces after %u iterations; %zu frames, %zu bytes, "
        "%.2f s\n",
        out.c_str(), replica.num_vertices(), replica.num_faces(), frame.iteration(), frames, bytes,
        seconds);
  return 0;
}

// Batch: SubmitJob, follow WatchJob, GetResult.
int run_job(const std::string& server, const std::string& in, const std::string& out,
            const RemeshFlags& flags, bool quiet) {
  const std::string out_format = format_from_path(out);
  v1::SnapshotFormat format = v1::SNAPSHOT_FORMAT_OBJ;
  if (out_format == "ply")
    format = v1::SNAPSHOT_FORMAT_PLY;
  else if (out_format == "drc")
    format = v1::SNAPSHOT_FORMAT_DRACO;
  else if (out_format != "obj")
    throw InputError(out + ": output format must be .obj, .ply or .drc");
  const v1::SessionParams params = session_params(in, flags);
  RemeshClient client(channel(server));
  const auto job = client.submit_job(read_file(in), params);
  if (!quiet) std::printf("job %s token %s\n", job.session_id().c_str(), job.token().c_str());
  auto watch = client.watch_job();
  v1::Frame f;
  while (watch->read(&f))
    if (!quiet && f.kind() != v1::Frame::KIND_HEARTBEAT) print_frame(f, f.ByteSizeLong());
  grpc::Status st = watch->finish();
  if (!st.ok()) throw RpcError("WatchJob", st);
  if (f.state() == v1::SESSION_STATE_FAILED) throw std::runtime_error("job failed: " + f.message());
  const auto result = client.result(format);
  std::ofstream o(out, std::ios::binary);
  if (!o) throw InputError(out + ": cannot write");
  o << result.data();
  client.close();
  if (!quiet)
    std::printf("wrote %s: %u vertices, %u faces after %u iterations\n", out.c_str(),
                result.num_vertices(), result.num_faces(), result.iteration());
  return 0;
}

int run_watch(const std::string& server, const std::string& session, const std::string& token,
              const std::string& out) {
  RemeshClient client(channel(server));
  client.use(session, token);
  auto stream = client.attach();
  Replica replica;
  v1::Frame frame;
  while (stream->read(&frame)) {
    replica.apply(frame);
    print_frame(frame, frame.ByteSizeLong());
    if (!out.empty() && frame.kind() != v1::Frame::KIND_HEARTBEAT)
      write_mesh(replica.to_mesh(), out);
    if (frame.state() == v1::SESSION_STATE_CLOSED) break;
  }
  grpc::Status st = stream->finish();
  if (!st.ok()) throw RpcError("Attach", st);
  (void)terminal;
  return 0;
}

// One edit of a session; the caller gives the sequence number (the CLI keeps no state).
struct EditArgs {
  std::uint64_t seq = 0;
  std::optional<double> target_edge, target_edge_rel;
  std::optional<std::uint32_t> step;
  bool pause = false, resume = false, cancel = false;
  StructuralEditFlags structural;
};

int run_edit(const std::string& server, const std::string& session, const std::string& token,
             const EditArgs& a) {
  const int chosen = a.target_edge.has_value() + a.target_edge_rel.has_value() +
                     a.step.has_value() + a.pause + a.resume + a.cancel + a.structural.skeleton() +
                     a.structural.region() + a.structural.handle_edit();
  if (chosen != 1)
    throw InputError(
        "give exactly one of --target-edge, --target-edge-rel, --step, --pause, --resume, "
        "--cancel, the skeleton flags (--add-bone ...), the region flags (--region-ball ...) or "
        "the handle flags (--roi --handle --transform)");
  RemeshClient client(channel(server));
  client.use(session, token);
  client.set_next_seq(a.seq);
  v1::EditResponse r;
  if (a.target_edge || a.target_edge_rel) {
    v1::Targets t;
    if (a.target_edge)
      t.set_target_edge(*a.target_edge);
    else
      t.set_target_edge_rel(*a.target_edge_rel);
    r = client.set_targets(t);
  } else if (a.step) {
    r = client.step(*a.step);
  } else if (a.structural.skeleton() || a.structural.region() || a.structural.handle_edit()) {
    r = send_structural_edit(client, a.structural);
  } else if (a.pause) {
    r = client.pause();
  } else if (a.resume) {
    r = client.resume();
  } else {
    r = client.cancel();
  }
  std::printf("seq %llu accepted: %s at iteration %u\n", static_cast<unsigned long long>(r.seq()),
              v1::SessionState_Name(r.state()).c_str() + std::strlen("SESSION_STATE_"),
              r.iteration());
  return 0;
}

// The load test: the given mesh, or the sample bracket made in code.
int run_loadtest_command(LoadtestOptions o, const std::string& mesh) {
  if (o.sessions < 1) throw InputError("--sessions must be >= 1");
  if (!(o.duration_seconds > 0)) throw InputError("--duration must be > 0");
  if (mesh.empty()) {
    o.mesh_bytes = write_mesh_to_memory(make_bracket(16), "off");
    o.mesh_format = "off";
    o.mesh_name = "bracket.off";
  } else {
    o.mesh_bytes = read_file(mesh);
    o.mesh_format = format_of(mesh);
    o.mesh_name = mesh;
  }
  std::printf("loadtest: %d sessions on %s for %.1f s, an edit every %.2f s per session\n",
              o.sessions, o.mesh_name.c_str(), o.duration_seconds, o.edit_interval_seconds);
  std::fflush(stdout);
  const LoadtestReport r = run_loadtest(o);
  print_report(r);
  return r.errors == 0 && r.sessions_held == r.sessions_requested ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynremesh-client: remesh on a dynremesh server, or watch a session"};
  app.require_subcommand(1);
  std::string server = "127.0.0.1:50051";
  app.add_option("--server", server, "Server address host:port")
      ->envname("DYNREMESH_SERVER")
      ->capture_default_str();
  app.add_option("--tls-ca", g_tls_ca_file, "Use TLS, trusting the CA certificates in FILE (PEM)")
      ->envname("DYNREMESH_TLS_CA");

  auto* remesh = app.add_subcommand("remesh", "Upload IN, remesh it on the server, save OUT");
  std::string in, out;
  RemeshFlags flags;
  bool quiet = false;
  remesh->add_option("--server", server, "Server address host:port");
  remesh->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  remesh->add_option("input", in, "Input mesh (obj, off, ply, stl, drc)")->required();
  remesh->add_option("output", out, "Output mesh (obj, off, ply)")->required();
  add_remesh_flags(remesh, flags);
  remesh->add_flag("--quiet", quiet, "Print nothing but errors");

  auto* job = app.add_subcommand("job", "Batch: submit IN as a job, wait, save the result OUT");
  job->add_option("--server", server, "Server address host:port");
  job->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  job->add_option("input", in, "Input mesh (obj, off, ply, stl, drc)")->required();
  job->add_option("output", out, "Output mesh (obj, ply, drc)")->required();
  add_remesh_flags(job, flags);
  job->add_flag("--quiet", quiet, "Print nothing but errors");

  auto* health = app.add_subcommand("health", "grpc.health.v1 check; exit 0 when SERVING");
  std::string health_service;
  health->add_option("--server", server, "Server address host:port");
  health->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  health->add_option("--service", health_service,
                     "Service name (default: the whole server; e.g. dynremesh.v1.Remesh)");

  auto* watch = app.add_subcommand("watch", "Follow a session's frames");
  std::string session, token, watch_out;
  watch->add_option("--server", server, "Server address host:port");
  watch->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  watch->add_option("--session", session, "Session id")->required();
  watch->add_option("--token", token, "Session token")->required();
  watch->add_option("--output", watch_out, "Rewrite this mesh file after every frame");

  auto* edit = app.add_subcommand("edit", "Send one edit to a session");
  EditArgs edit_args;
  edit->add_option("--server", server, "Server address host:port");
  edit->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  edit->add_option("--session", session, "Session id")->required();
  edit->add_option("--token", token, "Session token")->required();
  edit->add_option("--seq", edit_args.seq, "Sequence number (> the last accepted one)")
      ->required()
      ->check(CLI::PositiveNumber);
  edit->add_option("--target-edge", edit_args.target_edge, "SetTargets: target edge length L")
      ->check(CLI::PositiveNumber);
  edit->add_option("--target-edge-rel", edit_args.target_edge_rel,
                   "SetTargets: target edge as a multiple of the input's mean edge")
      ->check(CLI::PositiveNumber);
  edit->add_option("--step", edit_args.step, "Step: run N iterations")->check(CLI::PositiveNumber);
  edit->add_flag("--pause", edit_args.pause, "Pause");
  edit->add_flag("--resume", edit_args.resume, "Resume (run to the cap or convergence)");
  edit->add_flag("--cancel", edit_args.cancel, "Cancel");
  add_structural_edit_flags(edit, edit_args.structural);

  auto* loadtest = app.add_subcommand("loadtest", "N concurrent edited sessions; prints figures");
  LoadtestOptions lt;
  std::string lt_mesh;
  loadtest->add_option("--server", server, "Server address host:port");
  loadtest->add_option("--tls-ca", g_tls_ca_file, "CA certificates (PEM) for TLS");
  loadtest->add_option("--sessions", lt.sessions, "Concurrent sessions")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loadtest->add_option("--duration", lt.duration_seconds, "Seconds to run")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loadtest->add_option("--mesh", lt_mesh, "Mesh file (default: the sample bracket, made in code)");
  loadtest->add_option("--target-edge-rel", lt.target_edge_rel, "Target edge, relative")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loadtest->add_option("--edit-interval", lt.edit_interval_seconds, "Seconds between edits")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  loadtest
      ->add_option("--warmup", lt.warmup_seconds,
                   "Seconds between all sessions being up and the measuring window")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  loadtest->add_flag("--apply-frames", lt.apply_frames,
                     "Decode every frame into a replica (checks the stream; costs client CPU)");

  try {
    app.parse(argc, argv);
    if (edit->parsed()) return run_edit(server, session, token, edit_args);
    if (loadtest->parsed()) {
      lt.server = server;
      lt.tls_ca_pem = tls_ca_pem();
      return run_loadtest_command(lt, lt_mesh);
    }
    if (remesh->parsed()) return run_remesh(server, in, out, flags, quiet);
    if (health->parsed()) {
      const auto status = check_health(channel(server), health_service);
      std::printf("%s\n",
                  grpc::health::v1::HealthCheckResponse::ServingStatus_Name(status).c_str());
      return status == grpc::health::v1::HealthCheckResponse::SERVING ? 0 : 1;
    }
    if (job->parsed()) return run_job(server, in, out, flags, quiet);
    return run_watch(server, session, token, watch_out);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const RpcError& e) {
    std::cerr << e.what() << "\n";
    const auto c = e.code();
    return (c == grpc::StatusCode::INVALID_ARGUMENT || c == grpc::StatusCode::NOT_FOUND ||
            c == grpc::StatusCode::PERMISSION_DENIED || c == grpc::StatusCode::RESOURCE_EXHAUSTED ||
            c == grpc::StatusCode::FAILED_PRECONDITION)
               ? 2
               : 1;
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
}
