// dynremesh_service_bench: the service's figures on this machine (a program that prints them;
// never a timed test).
//
//  1. Codec, for a ~100k-face session (bunny.off at 0.835 x its mean edge, which gives about
//     100k faces): per iteration, the delta a subscriber gets (make_patch against what it had),
//     its encode time, the share of vertices it carries, and a full keyframe of the same state.
//     Reported: keyframe Draco size and encode time; delta size as % of the keyframe over the
//     iterations where fewer than 10% of the vertices are resent. Run twice: 1 with full
//     iterations (every vertex, as `dynremesh remesh`), 1b with active-set iterations (what
//     sessions run by default; --tau, --full-iterations, --full-sweep-every, --rings), then the
//     quality of both after the same number of iterations side by side (min angle, mean Q,
//     valence 6 %), mean step time and share of active vertices.
//  2. Streaming: the same session on an in-process server (loopback gRPC, 2 workers, checkpoints
//     on as in the default configuration); an attached client counts frames while it runs, once
//     with ACTIVE_SET_MODE_OFF and once with the session default (active set on).
//     Reported: frames/s sustained (the whole window and its second half), frames/s in the
//     steady state (a window as long from the first iteration at which the codec run 1b had
//     fewer than 10 % of the vertices active), and the encode-bound capacity 1 / (mean delta
//     encode time). Run 1b prints the per-frame costs of that steady state (step, capture,
//     quality figures, delta encode).
//  --codec-only stops after 1 and 1b; --skip-full leaves out the full-iteration runs;
//  --skip-latency leaves out 3; --log-level debug shows each step's timing and the checkpoints.
//  3. 50 sessions: `dynremesh-client loadtest` logic against the in-process server: p50/p95/p99 of
//     the time from sending an edit to the first frame reflecting it (the client runs on the same
//     2 cores), on the sample bracket and on kitten.off.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <thread>
#include <tuple>

#include "client/client.h"
#include "client/loadtest.h"
#include "core/io.h"
#include "core/quality.h"
#include "core/remesher.h"
#include "core/sample_part.h"
#include "server/delta.h"
#include "server/engine_params.h"
#include "server/frame_quality.h"
#include "server/metrics.h"
#include "server/server.h"
#include "server/session_picture.h"

namespace {

using namespace dynremesh;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct CodecFigures {
  std::size_t faces = 0, keyframe_bytes = 0;
  double keyframe_ms = 0, delta_ms_mean = 0;
  double small_delta_percent_mean = 0, small_delta_percent_max = 0;
  int small_deltas = 0;
  double local_resent = 0, local_percent = 0;        // the local change (see local_change)
  double step_ms_mean = 0, active_percent_mean = 0;  // over iterations 2..N
  // Per frame, iterations 2..N: the picture's capture and the quality figures.
  double capture_ms_mean = 0, quality_ms_mean = 0;
  ElementQuality quality;  // after the last iteration
  // Steady state: from the first iteration whose step worked on fewer than 10 % of the vertices
  // (0: none did), the mean per-frame costs and the slowest step.
  int steady_from = 0;
  double steady_step_ms = 0, steady_capture_ms = 0, steady_quality_ms = 0, steady_encode_ms = 0;
  double steady_step_max_ms = 0;
};

// Mean of v[from..] (0 when empty).
double mean_from(const std::vector<double>& v, std::size_t from) {
  if (from >= v.size()) return 0;
  return std::accumulate(v.begin() + static_cast<std::ptrdiff_t>(from), v.end(), 0.0) /
         static_cast<double>(v.size() - from);
}

// A local change, as an interactive edit of a region produces it: the engine relaxes the 10% of
// M's vertices nearest one vertex (Remesher::relax, the building block of step()), three times.
// Returns the share of vertices the subscriber's delta resends and the delta's size as % of a
// keyframe of the same state.
std::pair<double, double> local_change(Remesher& engine, service::SubscriberView& view,
                                       const wire::Quantization& q) {
  const Mesh& m = engine.mesh();
  std::vector<std::pair<double, VertexHandle>> by_distance;
  const Vec3 centre = m.point(*m.vertices().begin());
  for (auto v : m.vertices()) by_distance.emplace_back((m.point(v) - centre).sqrnorm(), v);
  std::sort(by_distance.begin(), by_distance.end());
  by_distance.resize(by_distance.size() / 10);
  for (int round = 0; round < 3; ++round)
    for (auto& [d, v] : by_distance) engine.relax(v);
  const service::MeshState state = service::capture(engine.mesh(), q);
  v1::MeshPatch delta, key;
  const service::PatchStats st = service::make_patch(state, view, q, &delta);
  service::SubscriberView fresh;
  service::make_patch(state, fresh, q, &key);
  return {
      100.0 * static_cast<double>(st.vertices_sent + st.vertices_moved) /
          static_cast<double>(state.num_vertices),
      100.0 * static_cast<double>(delta.ByteSizeLong()) / static_cast<double>(key.ByteSizeLong())};
}

CodecFigures bench_codec(const Mesh& input, double rel, int iterations,
                         const ActiveSetParams& active_set, bool classes, int parts, int threads) {
  RemeshParams p;
  p.targets = EdgeTargets::from_length(rel * mean_edge_length(input));
  p.active_set = active_set;
  p.relax_in_classes = classes;  // as sessions relax (ServiceOptions::relax_in_classes)
  p.relax_parts = parts;         // (ServiceOptions::relax_parts)
  p.threads = threads;
  const wire::Quantization q = service::quantization_for(input);
  Remesher engine(input, p);
  service::SubscriberView view;
  service::SessionPicture picture;  // as a session keeps it (server/session_picture.h)
  v1::MeshPatch first;
  service::make_patch(*picture.take(engine.mesh(), q, engine.skeleton(), nullptr), view, q, &first);
  CodecFigures out;
  std::vector<double> delta_ms, step_ms, active_percent, capture_ms, quality_ms;
  service::FrameQuality frame_quality;
  (void)frame_quality.figures(engine.mesh(), nullptr);
  if (active_set.enabled)
    std::printf(
        "\n1b. codec, active-set iterations (tau %.3g, %d full iterations, full every %d%s, %d "
        "parts)\n",
        active_set.tau, active_set.full_iterations, active_set.full_sweep_every,
        classes ? ", relaxation in classes" : "", parts);
  else
    std::printf("\n1. codec (one subscriber following every iteration), full iterations\n");
  std::printf("%4s %8s %8s %8s %8s %10s %10s %8s %8s %9s\n", "it", "faces", "active%", "step ms",
              "resent%", "delta B", "keyfr B", "delta%", "enc ms", "key ms");
  for (int it = 1; it <= iterations; ++it) {
    const auto ts = Clock::now();
    const ChangeSet cs = engine.step();
    step_ms.push_back(ms_since(ts));
    active_percent.push_back(100.0 * static_cast<double>(cs.counts.active_vertices) /
                             static_cast<double>(cs.num_vertices));
    // What a session does after every step besides encoding (server/service.cpp run_session):
    // capture the picture and the quality figures, with the engine held.
    auto tc = Clock::now();
    const std::shared_ptr<const service::MeshState> picture_now =
        picture.take(engine.mesh(), q, engine.skeleton(), &cs);
    const service::MeshState& state = *picture_now;
    capture_ms.push_back(ms_since(tc));
    tc = Clock::now();
    (void)frame_quality.figures(engine.mesh(), &cs);  // as a session does (frame_quality.h)
    quality_ms.push_back(ms_since(tc));
    v1::MeshPatch delta;
    auto t0 = Clock::now();
    const service::PatchStats st = service::make_patch(state, view, q, &delta);
    const double dms = ms_since(t0);
    service::SubscriberView fresh;
    v1::MeshPatch key;
    t0 = Clock::now();
    service::make_patch(state, fresh, q, &key);
    const double kms = ms_since(t0);
    const double resent = 100.0 * static_cast<double>(st.vertices_sent + st.vertices_moved) /
                          static_cast<double>(state.num_vertices);
    const double percent =
        100.0 * static_cast<double>(delta.ByteSizeLong()) / static_cast<double>(key.ByteSizeLong());
    std::printf("%4d %8zu %8.1f %8.0f %8.1f %10zu %10zu %8.1f %8.1f %9.1f\n", it, state.num_faces,
                active_percent.back(), step_ms.back(), resent, delta.ByteSizeLong(),
                key.ByteSizeLong(), percent, dms, kms);
    std::fflush(stdout);
    delta_ms.push_back(dms);
    if (!out.steady_from && active_percent.back() < 10.0) out.steady_from = it;
    out.faces = state.num_faces;
    out.keyframe_bytes = key.ByteSizeLong();
    out.keyframe_ms = kms;
    if (resent < 10.0) {
      ++out.small_deltas;
      out.small_delta_percent_mean += percent;
      out.small_delta_percent_max = std::max(out.small_delta_percent_max, percent);
    }
  }
  if (out.small_deltas) out.small_delta_percent_mean /= out.small_deltas;
  out.quality = element_quality(engine.mesh(), p.targets.target());
  auto mean_after_first = [](const std::vector<double>& v) {
    return v.size() > 1 ? std::accumulate(v.begin() + 1, v.end(), 0.0) / double(v.size() - 1) : 0;
  };
  out.step_ms_mean = mean_after_first(step_ms);
  out.capture_ms_mean = mean_after_first(capture_ms);
  out.quality_ms_mean = mean_after_first(quality_ms);
  out.active_percent_mean = mean_after_first(active_percent);
  if (out.steady_from) {
    const auto from = static_cast<std::size_t>(out.steady_from - 1);
    out.steady_step_ms = mean_from(step_ms, from);
    out.steady_capture_ms = mean_from(capture_ms, from);
    out.steady_quality_ms = mean_from(quality_ms, from);
    out.steady_encode_ms = mean_from(delta_ms, from);
    out.steady_step_max_ms =
        *std::max_element(step_ms.begin() + static_cast<std::ptrdiff_t>(from), step_ms.end());
  }
  std::printf(
      "after %d iterations: min angle %.2f, mean Q %.4f, valence 6 %.1f%%; mean step %.0f ms\n",
      iterations, out.quality.min_angle, out.quality.mean_triangle_quality,
      out.quality.percent_interior_valence_6, out.step_ms_mean);
  std::tie(out.local_resent, out.local_percent) = local_change(engine, view, q);
  std::printf(
      "local change (10%% of the vertices relaxed 3x): %.1f%% resent, delta %.1f%% of a "
      "keyframe\n",
      out.local_resent, out.local_percent);
  // Iteration 1 rewires most of the mesh; the sustained figure leaves it out.
  if (delta_ms.size() > 1)
    out.delta_ms_mean = std::accumulate(delta_ms.begin() + 1, delta_ms.end(), 0.0) /
                        static_cast<double>(delta_ms.size() - 1);
  return out;
}

struct StreamFigures {
  double frames_per_second = 0, iterations_per_second = 0;
  double late_frames_per_second = 0;  // over the second half of the window
  std::size_t frames = 0;
  std::uint32_t first_iteration = 0, last_iteration = 0;
  // The steady-state window: as long, from the first frame of iteration >= steady_from (the
  // codec run's first iteration with fewer than 10 % of the vertices active; the engine is
  // deterministic, so the session reaches the same state there).
  double steady_frames_per_second = 0;
  std::size_t steady_frames = 0;
  std::uint32_t steady_first_iteration = 0, steady_last_iteration = 0;
  // The quality figures of the last frame of the first window (what a viewer sees after it).
  double last_min_angle = 0, last_mean_quality = 0, last_valence_6 = 0;
};

StreamFigures bench_stream(const std::string& mesh_path, double rel, double seconds,
                           const std::string& checkpoint_dir, v1::ActiveSetMode active_set,
                           std::uint32_t steady_from, bool probe, bool classes, int parts) {
  service::ServiceOptions o;
  o.workers = 2;
  o.checkpoint_dir = checkpoint_dir;
  o.active_set_probe = probe;
  o.relax_in_classes = classes;
  o.relax_parts = parts;
  service::Server server("127.0.0.1:0", o);
  client::RemeshClient c(client::RemeshClient::connect(server.address()));
  std::ifstream in(mesh_path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  v1::SessionParams p;
  p.set_format("off");
  p.set_name(mesh_path);
  p.set_iterations(100'000);
  p.mutable_targets()->set_target_edge_rel(rel);
  p.set_active_set(active_set);
  c.create_session(bytes.str(), p);
  auto stream = c.attach();
  c.resume();
  v1::Frame f;
  StreamFigures out;
  // Start the clock after the first two iterations (the first rewires everything).
  while (stream->read(&f) && f.iteration() < 2) {
  }
  const auto t0 = Clock::now();
  const std::uint32_t it0 = f.iteration();
  std::size_t late = 0;
  double s = 0;
  bool first_done = false, steady_started = false;
  Clock::time_point ts;
  // Both windows: the first from iteration 2, the steady one from iteration steady_from (it may
  // start inside the first); reading stops once both are over.
  do {
    if (!steady_started && steady_from > 0 && f.iteration() >= steady_from) {
      steady_started = true;
      ts = Clock::now();
      out.steady_first_iteration = f.iteration();
    }
    if (!first_done && ms_since(t0) >= seconds * 1000) {
      first_done = true;
      s = ms_since(t0) / 1000;
      out.last_iteration = f.iteration();
    }
    const bool steady_done = steady_from == 0 || (steady_started && ms_since(ts) >= seconds * 1000);
    if (first_done && steady_done) break;
    if (!stream->read(&f)) break;
    if (f.kind() != v1::Frame::KIND_DELTA) continue;
    if (!first_done) {
      ++out.frames;
      if (ms_since(t0) >= seconds * 500) ++late;
      if (f.has_quality()) {
        out.last_min_angle = f.quality().min_angle();
        out.last_mean_quality = f.quality().mean_quality();
        out.last_valence_6 = f.quality().percent_valence_6();
      }
    }
    if (steady_started && ms_since(ts) < seconds * 1000) {
      ++out.steady_frames;
      out.steady_last_iteration = f.iteration();
    }
  } while (true);
  if (!first_done) {
    s = ms_since(t0) / 1000;
    out.last_iteration = f.iteration();
  }
  out.frames_per_second = static_cast<double>(out.frames) / s;
  out.late_frames_per_second = static_cast<double>(late) / (s / 2);
  out.iterations_per_second = static_cast<double>(out.last_iteration - it0) / s;
  out.first_iteration = it0;
  if (steady_started)
    out.steady_frames_per_second =
        static_cast<double>(out.steady_frames) / std::min(ms_since(ts) / 1000, seconds);
  c.close();
  stream->cancel();
  stream->finish();
  return out;
}

// The server's own edit-to-frame histogram (arrival to the frame handed to gRPC): what the
// client's figure adds on top is its own reading of the stream, in the same process here.
void print_server_latency(service::Metrics& metrics) {
  for (const auto& family : metrics.registry()->Collect()) {
    if (family.name != "dynremesh_edit_to_frame_seconds" || family.metric.empty()) continue;
    const auto& h = family.metric.front().histogram;
    std::printf("server-side edit-to-frame: %llu edits;", (unsigned long long)h.sample_count);
    for (const auto& b : h.bucket)
      if (b.upper_bound == 0.01 || b.upper_bound == 0.05 || b.upper_bound == 0.1 ||
          b.upper_bound == 0.25)
        std::printf(
            " <= %.0f ms %.2f%%", b.upper_bound * 1e3,
            h.sample_count ? 100.0 * double(b.cumulative_count) / double(h.sample_count) : 0.0);
    std::printf("\n");
  }
}

client::LoadtestReport bench_sessions(int sessions, double seconds, const std::string& mesh_bytes,
                                      const std::string& name, double rel) {
  service::ServiceOptions o;
  o.workers = 2;
  o.max_sessions = static_cast<std::size_t>(sessions) + 4;
  service::Server server("127.0.0.1:0", o);
  client::LoadtestOptions lt;
  lt.server = server.address();
  lt.sessions = sessions;
  lt.duration_seconds = seconds;
  lt.mesh_bytes = mesh_bytes;
  lt.mesh_name = name;
  lt.mesh_format = "off";
  lt.target_edge_rel = rel;
  client::LoadtestReport report = client::run_loadtest(lt);
  print_server_latency(server.service().metrics());
  return report;
}

// Part 3: concurrent edited sessions on the sample bracket and on kitten.
std::pair<client::LoadtestReport, client::LoadtestReport> bench_latency(int sessions,
                                                                        double load_seconds,
                                                                        const std::string& meshes) {
  std::printf("\n3. %d concurrent sessions, an edit every 0.25 s each (%.0f s per mesh)\n",
              sessions, load_seconds);
  const std::string bracket = write_mesh_to_memory(make_bracket(16), "off");
  client::LoadtestReport lb = bench_sessions(sessions, load_seconds, bracket, "bracket.off", 0.5);
  std::printf("-- bracket (sample part, %d faces):\n",
              static_cast<int>(make_bracket(16).n_faces()));
  client::print_report(lb);
  std::ifstream kin(meshes + "/kitten.off", std::ios::binary);
  std::ostringstream kitten;
  kitten << kin.rdbuf();
  client::LoadtestReport lk =
      bench_sessions(sessions, load_seconds, kitten.str(), "kitten.off", 1.0);
  std::printf("-- kitten.off (5000 faces, target 1.0 x mean edge):\n");
  client::print_report(lk);

  return {lb, lk};
}

void print_latency_target(int sessions, const client::LoadtestReport& lb,
                          const client::LoadtestReport& lk) {
  std::printf(
      "edit-to-frame p99, %d sessions bracket %.1f ms, kitten %.1f ms  [< 100 ms] %s\n", sessions,
      lb.percentile(99) * 1e3, lk.percentile(99) * 1e3,
      std::max(lb.percentile(99), lk.percentile(99)) < 0.1 ? "met" : "NOT met (kitten or bracket)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dynremesh_service_bench: frame sizes, encode times, frames/s, edit latency"};
  std::string meshes = DYNREMESH_MESH_DIR;
  std::string big = "bunny.off";
  double rel = 0.835;
  int iterations = 40, sessions = 50;
  double stream_seconds = 20, load_seconds = 20;
  app.add_option("--meshes", meshes, "Folder of the shared meshes")->capture_default_str();
  app.add_option("--mesh", big, "The large session's mesh (OFF)")->capture_default_str();
  app.add_option("--target-edge-rel", rel, "Its target edge (0.835 x mean: ~100k faces on bunny)")
      ->capture_default_str();
  app.add_option("--iterations", iterations, "Codec iterations")->capture_default_str();
  app.add_option("--stream-seconds", stream_seconds, "Streaming run")->capture_default_str();
  app.add_option("--sessions", sessions, "Concurrent sessions of the latency run")
      ->capture_default_str();
  app.add_option("--load-seconds", load_seconds, "Latency run per mesh")->capture_default_str();
  ActiveSetParams active = service::session_active_set(true);  // what sessions run
  bool classes = false;
  int parts = service::kSessionRelaxParts;
  int threads = 0;
  bool codec_only = false, skip_full = false, latency_only = false, skip_latency = false;
  std::string log_level = "warn";
  app.add_option("--tau", active.tau, "Active-set run: move threshold (x L)")
      ->capture_default_str();
  app.add_option("--full-iterations", active.full_iterations, "Active-set run: first full steps")
      ->capture_default_str();
  app.add_option("--full-sweep-every", active.full_sweep_every,
                 "Active-set run: every K-th step full (0: never)")
      ->capture_default_str();
  app.add_option("--rings", active.rings, "Active-set run: rings around the seeds")
      ->capture_default_str();
  app.add_option("--check-slices", active.check_slices,
                 "Active-set run: the whole-mesh check spread over this many steps (1: one full "
                 "step)")
      ->capture_default_str();
  app.add_option("--probe", active.probe,
                 "Active-set runs (1b and the streamed session): the whole-mesh check as a probe "
                 "first (active_set.h)")
      ->capture_default_str();
  app.add_option(
         "--classes", classes,
         "Active-set runs (1b and the streamed session): relaxation in vertex classes, each "
         "class planned on the machine's threads (0: in vertex order, the sessions' "
         "default)")
      ->capture_default_str();
  app.add_option("--parts", parts,
                 "Active-set runs and the streamed sessions: the relaxation sweep in this many "
                 "parts at once (RemeshParams::relax_parts; 0: vertex order)")
      ->capture_default_str();
  app.add_option(
         "--threads", threads,
         "Codec run 1b: threads of the probe and, with --classes, of the class sweep (0: all; "
         "sessions use all)")
      ->capture_default_str();
  app.add_flag("--codec-only", codec_only, "Only the codec runs (1 and 1b)");
  app.add_flag("--skip-full", skip_full, "Skip the full-iteration codec run (1)");
  app.add_flag("--latency-only", latency_only, "Only the concurrent sessions' latency run (3)");
  app.add_flag("--skip-latency", skip_latency,
               "Leave out the concurrent sessions' latency run (3)");
  app.add_option("--log-level", log_level, "spdlog level (debug: per-step timing, checkpoints)")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  spdlog::set_level(spdlog::level::from_str(log_level));
  const std::string big_path = meshes + "/" + big;
  try {
    if (latency_only) {
      const auto [lb, lk] = bench_latency(sessions, load_seconds, meshes);
      print_latency_target(sessions, lb, lk);
      return 0;
    }
    const LoadedMesh input = load_mesh(big_path);
    std::printf("service benchmark: %s (%zu faces) at %.3f x mean edge; %u hardware threads\n",
                big_path.c_str(), input.mesh.n_faces(), rel, std::thread::hardware_concurrency());
    const CodecFigures codec =
        skip_full ? CodecFigures{}
                  : bench_codec(input.mesh, rel, iterations, ActiveSetParams{}, false, 0, 1);
    const CodecFigures codec_active =
        bench_codec(input.mesh, rel, iterations, active, classes, parts, threads);
    std::printf("\nfull vs active-set iterations after %d iterations\n", iterations);
    std::printf("%-28s %12s %12s\n", "", "full", "active-set");
    std::printf("%-28s %12zu %12zu\n", "faces", codec.faces, codec_active.faces);
    std::printf("%-28s %12.2f %12.2f\n", "min angle (deg)", codec.quality.min_angle,
                codec_active.quality.min_angle);
    std::printf("%-28s %12.4f %12.4f\n", "mean Q", codec.quality.mean_triangle_quality,
                codec_active.quality.mean_triangle_quality);
    std::printf("%-28s %12.2f %12.2f\n", "valence 6 (%)", codec.quality.percent_interior_valence_6,
                codec_active.quality.percent_interior_valence_6);
    std::printf("%-28s %12.2f %12.2f\n", "min angle < 30 deg (%)",
                codec.quality.percent_min_angle_below_30,
                codec_active.quality.percent_min_angle_below_30);
    std::printf("%-28s %12.0f %12.0f\n", "mean step, it 2.. (ms)", codec.step_ms_mean,
                codec_active.step_ms_mean);
    std::printf("%-28s %12.1f %12.1f\n", "capture per frame (ms)", codec.capture_ms_mean,
                codec_active.capture_ms_mean);
    std::printf("%-28s %12.1f %12.1f\n", "quality figures/frame (ms)", codec.quality_ms_mean,
                codec_active.quality_ms_mean);
    std::printf("%-28s %12.1f %12.1f\n", "mean active vertices (%)", codec.active_percent_mean,
                codec_active.active_percent_mean);
    std::printf("%-28s %12.1f %12.1f\n", "delta/keyframe, <10% resent",
                codec.small_delta_percent_mean, codec_active.small_delta_percent_mean);
    std::printf("%-28s %12d %12d\n", "deltas with <10% resent", codec.small_deltas,
                codec_active.small_deltas);
    if (codec_active.steady_from) {
      const CodecFigures& c = codec_active;
      const double sum =
          c.steady_step_ms + c.steady_capture_ms + c.steady_quality_ms + c.steady_encode_ms;
      std::printf(
          "active-set per frame from iteration %d (< 10%% active): step %.1f ms (slowest %.0f), "
          "capture %.1f, quality %.1f, delta encode %.1f; sum %.1f ms (%.1f frames/s)\n",
          c.steady_from, c.steady_step_ms, c.steady_step_max_ms, c.steady_capture_ms,
          c.steady_quality_ms, c.steady_encode_ms, sum, sum > 0 ? 1000 / sum : 0);
    }
    if (codec_only) return 0;

    std::printf("\n2. streaming over loopback gRPC (%.0f s)\n", stream_seconds);
    const std::string ckpt =
        (std::filesystem::temp_directory_path() / "dynremesh_service_bench_ckpt").string();
    std::filesystem::remove_all(ckpt);
    StreamFigures stream_full;
    if (!skip_full) {
      stream_full = bench_stream(big_path, rel, stream_seconds, ckpt, v1::ACTIVE_SET_MODE_OFF, 0,
                                 false, false, parts);
      std::filesystem::remove_all(ckpt);
      std::printf(
          "full iterations: frames/s %.2f, second half %.2f (iterations %u..%u, %zu deltas)\n",
          stream_full.frames_per_second, stream_full.late_frames_per_second,
          stream_full.first_iteration, stream_full.last_iteration, stream_full.frames);
    }
    const StreamFigures stream = bench_stream(
        big_path, rel, stream_seconds, ckpt, v1::ACTIVE_SET_MODE_UNSPECIFIED,
        static_cast<std::uint32_t>(codec_active.steady_from), active.probe, classes, parts);
    std::filesystem::remove_all(ckpt);
    std::printf(
        "active-set (session default%s): frames/s %.2f, second half %.2f (iterations %u..%u, %zu "
        "deltas); last frame: min angle %.2f, mean Q %.4f, valence 6 %.1f%%\n",
        active.probe ? "" : ", probe off", stream.frames_per_second, stream.late_frames_per_second,
        stream.first_iteration, stream.last_iteration, stream.frames, stream.last_min_angle,
        stream.last_mean_quality, stream.last_valence_6);
    if (stream.steady_frames)
      std::printf(
          "active-set, steady state (from iteration %d, the first with < 10%% active): frames/s "
          "%.2f over %.0f s (iterations %u..%u, %zu deltas)\n",
          codec_active.steady_from, stream.steady_frames_per_second, stream_seconds,
          stream.steady_first_iteration, stream.steady_last_iteration, stream.steady_frames);

    const auto [lb, lk] = skip_latency ? std::pair<client::LoadtestReport, client::LoadtestReport>{}
                                       : bench_latency(sessions, load_seconds, meshes);

    // The sessions run active-set iterations by default: their figures.
    const CodecFigures& ca = codec_active;
    std::printf("\nsummary, active-set sessions (targets in brackets)\n");
    std::printf("session faces                 %zu\n", ca.faces);
    std::printf("keyframe                      %zu bytes, encoded in %.1f ms\n", ca.keyframe_bytes,
                ca.keyframe_ms);
    std::printf("delta encode, mean            %.1f ms (capacity %.1f frames/s)\n",
                ca.delta_ms_mean, ca.delta_ms_mean > 0 ? 1000 / ca.delta_ms_mean : 0);
    std::printf("frames/s sustained, full      %.2f (second half %.2f)\n",
                stream_full.frames_per_second, stream_full.late_frames_per_second);
    std::printf("frames/s sustained, active    %.2f (second half %.2f)  [>= 20] %s\n",
                stream.frames_per_second, stream.late_frames_per_second,
                stream.frames_per_second >= 20 ? "met" : "NOT met");
    std::printf("frames/s steady state, active %.2f (from iteration %d)  [>= 20] %s\n",
                stream.steady_frames_per_second, codec_active.steady_from,
                stream.steady_frames_per_second >= 20 ? "met" : "NOT met");
    if (ca.small_deltas)
      std::printf(
          "delta / keyframe, <10%% resent  mean %.1f%%, max %.1f%% over %d deltas  [<= 15%%] %s\n",
          ca.small_delta_percent_mean, ca.small_delta_percent_max, ca.small_deltas,
          ca.small_delta_percent_max <= 15 ? "met" : "NOT met");
    else
      std::printf(
          "delta / keyframe, <10%% resent  no iteration resent fewer than 10%% of the "
          "vertices in %d iterations\n",
          iterations);
    std::printf(
        "delta / keyframe, local change  %.1f%% (%.1f%% of the vertices resent)  [<= 15%%] %s\n",
        ca.local_percent, ca.local_resent, ca.local_percent <= 15 ? "met" : "NOT met");
    if (!skip_latency) print_latency_target(sessions, lb, lk);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
