#include "client/loadtest.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <mutex>
#include <thread>

#include "client/client.h"

namespace dynremesh::client {

namespace {

using Clock = std::chrono::steady_clock;

// What one session contributes; merged into the report at the end.
struct SessionRun {
  bool held = false;
  std::uint64_t iterations = 0, frames = 0, bytes = 0, keyframe_bytes = 0, edits = 0,
                unanswered = 0, errors = 0;
  std::vector<double> latencies;
  std::vector<std::string> messages;

  std::mutex m;  // the reader thread and the editing thread share `pending`
  std::deque<std::pair<std::uint64_t, Clock::time_point>> pending;
  void error(const std::string& what) {
    std::lock_guard lock(m);
    ++errors;
    if (messages.size() < 3) messages.push_back(what);
  }
};

// Reads the stream: counts frames, bytes and iterations, and answers pending edits.
void read_frames(RemeshClient::Stream& stream, SessionRun& run, bool apply) {
  Replica replica;
  v1::Frame f;
  std::uint32_t first_iteration = 0, last_iteration = 0;
  bool first = true;
  while (stream.read(&f)) {
    const auto now = Clock::now();
    const std::size_t n = f.ByteSizeLong();
    if (apply) {
      try {
        replica.apply(f);
      } catch (const std::exception& e) {
        run.error(std::string("frame: ") + e.what());
        return;
      }
    }
    std::lock_guard lock(run.m);
    ++run.frames;
    run.bytes += n;
    if (f.kind() == v1::Frame::KIND_KEYFRAME) run.keyframe_bytes += n;
    if (first) first_iteration = f.iteration();
    first = false;
    last_iteration = std::max(last_iteration, f.iteration());
    run.iterations = last_iteration - first_iteration;
    while (!run.pending.empty() && run.pending.front().first <= f.last_applied_seq()) {
      run.latencies.push_back(
          std::chrono::duration<double>(now - run.pending.front().second).count());
      run.pending.pop_front();
    }
    if (f.state() == v1::SESSION_STATE_FAILED) {
      ++run.errors;
      if (run.messages.size() < 3) run.messages.push_back("session failed: " + f.message());
    }
  }
}

void run_session(const LoadtestOptions& o, Clock::time_point end, SessionRun& run) {
  RemeshClient c(RemeshClient::connect(o.server));
  v1::SessionParams p;
  p.set_format(o.mesh_format);
  p.set_name(o.mesh_name);
  p.set_iterations(100'000);
  p.mutable_targets()->set_target_edge_rel(o.target_edge_rel);
  try {
    c.create_session(o.mesh_bytes, p);
  } catch (const std::exception& e) {
    run.error(e.what());
    return;
  }
  auto stream = c.attach();
  std::thread reader([&] { read_frames(*stream, run, o.apply_frames); });
  bool ok = true;
  try {
    c.resume();
    // Alternate between two nearby targets: every edit changes the band the frames report.
    for (int k = 1; Clock::now() < end; ++k) {
      std::this_thread::sleep_until(std::min(
          end, Clock::now() +
                   std::chrono::microseconds(static_cast<long>(o.edit_interval_seconds * 1e6))));
      if (Clock::now() >= end) break;
      v1::Targets t;
      t.set_target_edge_rel(o.target_edge_rel * (k % 2 ? 1.05 : 1.0));
      {
        std::lock_guard lock(run.m);
        run.pending.emplace_back(c.last_seq() + 1, Clock::now());
        ++run.edits;
      }
      c.set_targets(t);
    }
  } catch (const std::exception& e) {
    run.error(e.what());
    ok = false;
  }
  // Give the last edits a moment to show up in a frame, then stop.
  const auto grace = Clock::now() + std::chrono::seconds(2);
  for (;;) {
    {
      std::lock_guard lock(run.m);
      if (run.pending.empty() || Clock::now() >= grace) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stream->cancel();
  reader.join();
  const grpc::Status st = stream->finish();
  if (!st.ok() && st.error_code() != grpc::StatusCode::CANCELLED) {
    run.error("Attach: " + st.error_message());
    ok = false;
  }
  try {
    c.close();
  } catch (const std::exception& e) {
    run.error(e.what());
    ok = false;
  }
  std::lock_guard lock(run.m);
  run.unanswered = run.pending.size();
  run.held = ok;
}

}  // namespace

double LoadtestReport::percentile(double p) const {
  if (latencies.empty()) return 0;
  std::vector<double> v = latencies;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank > 0 ? rank - 1 : 0)];
}

LoadtestReport run_loadtest(const LoadtestOptions& o) {
  std::vector<SessionRun> runs(static_cast<std::size_t>(o.sessions));
  const auto t0 = Clock::now();
  const auto end = t0 + std::chrono::microseconds(static_cast<long>(o.duration_seconds * 1e6));
  std::vector<std::thread> threads;
  for (auto& run : runs) threads.emplace_back([&] { run_session(o, end, run); });
  for (auto& t : threads) t.join();
  LoadtestReport r;
  r.sessions_requested = o.sessions;
  r.seconds = std::max(o.duration_seconds, 1e-9);
  for (auto& run : runs) {
    r.sessions_held += run.held;
    r.iterations += run.iterations;
    r.frames += run.frames;
    r.frame_bytes += run.bytes;
    r.keyframe_bytes += run.keyframe_bytes;
    r.edits_sent += run.edits;
    r.edits_unanswered += run.unanswered;
    r.errors += run.errors;
    r.latencies.insert(r.latencies.end(), run.latencies.begin(), run.latencies.end());
    for (auto& m : run.messages)
      if (r.messages.size() < 5) r.messages.push_back(m);
  }
  return r;
}

void print_report(const LoadtestReport& r) {
  std::printf("sessions held: %d of %d for %.1f s\n", r.sessions_held, r.sessions_requested,
              r.seconds);
  std::printf("iterations/s: %.2f (%llu iterations)\n",
              static_cast<double>(r.iterations) / r.seconds,
              static_cast<unsigned long long>(r.iterations));
  std::printf("frames/s: %.2f\n", static_cast<double>(r.frames) / r.seconds);
  std::printf("frame bytes/s: %.0f (%llu bytes, of which keyframes %llu)\n",
              static_cast<double>(r.frame_bytes) / r.seconds,
              static_cast<unsigned long long>(r.frame_bytes),
              static_cast<unsigned long long>(r.keyframe_bytes));
  std::printf(
      "edit-to-frame latency ms: p50 %.1f  p95 %.1f  p99 %.1f  (%zu answered of %llu sent, "
      "%llu unanswered)\n",
      r.percentile(50) * 1e3, r.percentile(95) * 1e3, r.percentile(99) * 1e3, r.latencies.size(),
      static_cast<unsigned long long>(r.edits_sent),
      static_cast<unsigned long long>(r.edits_unanswered));
  std::printf("errors: %llu\n", static_cast<unsigned long long>(r.errors));
  for (const auto& m : r.messages) std::printf("  error: %s\n", m.c_str());
  std::fflush(stdout);
}

}  // namespace dynremesh::client
