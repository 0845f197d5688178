#include "client/loadtest.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <limits>
#include <mutex>
#include <thread>

#include "client/client.h"

namespace dynremesh::client {

namespace {

using Clock = std::chrono::steady_clock;

// The measuring window: it opens `warmup` seconds after every session has been created, attached
// and resumed (or has failed), so that uploads and the first, expensive iterations stay out of
// the figures, and lasts `duration` seconds.
class Window {
 public:
  Window(int sessions, double warmup, double duration)
      : waiting_(sessions), warmup_(warmup), duration_(duration) {}
  void arrive() {
    std::lock_guard lock(m_);
    if (--waiting_ > 0) return;
    const auto start = Clock::now() + seconds(warmup_);
    start_ = start.time_since_epoch().count();
    end_ = (start + seconds(duration_)).time_since_epoch().count();
    cv_.notify_all();
  }
  // Blocks until every session has arrived; returns the window.
  std::pair<Clock::time_point, Clock::time_point> wait() {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return waiting_ <= 0; });
    return {at(start_), at(end_)};
  }
  bool contains(Clock::time_point t) const {
    const auto r = t.time_since_epoch().count();
    return r >= start_.load() && r <= end_.load();
  }

 private:
  static Clock::duration seconds(double s) {
    return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
  }
  static Clock::time_point at(Clock::rep r) { return Clock::time_point(Clock::duration(r)); }
  std::mutex m_;
  std::condition_variable cv_;
  int waiting_;
  const double warmup_, duration_;
  std::atomic<Clock::rep> start_{std::numeric_limits<Clock::rep>::max()},
      end_{std::numeric_limits<Clock::rep>::max()};
};

// What one session contributes; merged into the report at the end.
struct SessionRun {
  bool held = false;
  std::uint64_t iterations = 0, frames = 0, bytes = 0, keyframe_bytes = 0, edits = 0,
                unanswered = 0, errors = 0;
  std::vector<double> latencies;
  std::vector<std::string> messages;

  std::atomic<std::uint32_t> seen_iteration{0};  // the newest iteration the reader has seen
  std::atomic<bool> stream_ended{false};
  std::mutex m;  // the reader thread and the editing thread share `pending`
  std::deque<std::pair<std::uint64_t, Clock::time_point>> pending;
  void error(const std::string& what) {
    std::lock_guard lock(m);
    ++errors;
    if (messages.size() < 3) messages.push_back(what);
  }
};

// Reads the stream: counts frames, bytes and iterations, and answers pending edits.
void read_frames(RemeshClient::Stream& stream, SessionRun& run, bool apply, const Window& window) {
  Replica replica;
  v1::Frame f;
  std::uint32_t first_iteration = 0, last_iteration = 0;
  bool first = true;
  while (stream.read(&f)) {
    const auto now = Clock::now();
    run.seen_iteration = std::max(run.seen_iteration.load(), f.iteration());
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
    if (window.contains(now)) {
      ++run.frames;
      run.bytes += n;
      if (f.kind() == v1::Frame::KIND_KEYFRAME) run.keyframe_bytes += n;
      if (first) first_iteration = f.iteration();
      first = false;
      last_iteration = std::max(last_iteration, f.iteration());
      run.iterations = last_iteration - first_iteration;
    }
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
  run.stream_ended = true;
}

// Each session's edits are offset by index/sessions of the interval, so that they do not all
// arrive at once.
void run_session(const LoadtestOptions& o, Window& window, SessionRun& run, int index) {
  RemeshClient c(RemeshClient::connect(o.server, o.tls_ca_pem));
  v1::SessionParams p;
  p.set_format(o.mesh_format);
  p.set_name(o.mesh_name);
  p.set_iterations(100'000);
  p.mutable_targets()->set_target_edge_rel(o.target_edge_rel);
  try {
    c.create_session(o.mesh_bytes, p);
  } catch (const std::exception& e) {
    run.error(e.what());
    window.arrive();
    return;
  }
  auto stream = c.attach();
  std::thread reader([&] { read_frames(*stream, run, o.apply_frames, window); });
  bool ok = true;
  try {
    try {
      c.resume();
    } catch (...) {
      window.arrive();
      throw;
    }
    // Up: past the first two iterations (the first rewires most of the mesh).
    const auto give_up = Clock::now() + std::chrono::seconds(120);
    while (run.seen_iteration < 2 && !run.stream_ended && Clock::now() < give_up)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    window.arrive();
    const auto [start, end] = window.wait();
    std::this_thread::sleep_until(
        start + std::chrono::microseconds(static_cast<long>(o.edit_interval_seconds * 1e6 * index /
                                                            std::max(1, o.sessions))));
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
  Window window(o.sessions, o.warmup_seconds, o.duration_seconds);
  std::vector<std::thread> threads;
  for (int i = 0; i < o.sessions; ++i)
    threads.emplace_back([&, i] { run_session(o, window, runs[i], i); });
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
