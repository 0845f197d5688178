#include "core/relaxation_classes.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>

namespace dynremesh {

std::vector<std::vector<std::size_t>> disjoint_classes(
    std::size_t n, std::size_t num_vertices,
    const std::function<void(std::size_t, std::vector<VertexHandle>&)>& core) {
  // Per vertex, the classes holding it: the first 64 as bits (a mesh needs 14-15 classes), the
  // rest in a list (only at vertices of very high valence). The greedy choice is the same either
  // way: the first class none of the item's vertices is in.
  constexpr std::size_t kBits = 64;
  std::vector<std::uint64_t> low(num_vertices, 0);
  std::vector<std::vector<int>> high;  // per vertex, classes >= kBits; sized on first use
  std::vector<std::size_t> seen_by;    // per class >= kBits: the last item that met it
  std::vector<std::vector<std::size_t>> classes;
  std::vector<VertexHandle> vertices;
  for (std::size_t i = 0; i < n; ++i) {
    vertices.clear();
    core(i, vertices);
    std::uint64_t taken = 0;
    for (auto v : vertices) taken |= low[v.idx()];
    std::size_t c = 0;
    if (~taken != 0) {
      c = static_cast<std::size_t>(std::countr_zero(~taken));
    } else {
      if (!high.empty())
        for (auto v : vertices)
          for (int h : high[v.idx()]) seen_by[h - kBits] = i;
      c = kBits;
      while (c < classes.size() && seen_by[c - kBits] == i) ++c;
    }
    if (c == classes.size()) {
      classes.emplace_back();
      if (c >= kBits) seen_by.push_back(n);  // no item yet
    }
    classes[c].push_back(i);
    if (c < kBits) {
      for (auto v : vertices) low[v.idx()] |= std::uint64_t{1} << c;
    } else {
      high.resize(num_vertices);
      for (auto v : vertices) high[v.idx()].push_back(static_cast<int>(c));
    }
  }
  return classes;
}

namespace {

// Threads kept for the life of the process: the map builder's per-thread buffers and Floater
// weight cache (thread_local, local_param.cpp) then stay warm from one class to the next,
// where threads started per call would rebuild them for every class. One job at a time; a
// caller that finds the pool busy (another thread's job) runs its items itself.
class WorkerPool {
 public:
  static WorkerPool& instance() {
    static WorkerPool pool;
    return pool;
  }

  // Runs work(i) for i in [0, n) on the caller and up to `helpers` pool threads.
  void run(std::size_t n, int helpers, const std::function<void(std::size_t)>& work) {
    std::unique_lock busy(job_mutex_, std::try_to_lock);
    if (!busy.owns_lock()) return run_items(n, work);
    {
      std::lock_guard lock(m_);
      while (static_cast<int>(threads_.size()) < helpers)
        threads_.emplace_back([this, index = static_cast<int>(threads_.size())] { loop(index); });
      work_ = &work;
      n_ = n;
      next_ = 0;
      helpers_ = helpers;
      pending_ = helpers;
      failure_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    take_items();
    std::unique_lock lock(m_);
    done_.wait(lock, [&] { return pending_ == 0; });
    work_ = nullptr;
    if (failure_) std::rethrow_exception(failure_);
  }

  ~WorkerPool() {
    {
      std::lock_guard lock(m_);
      stop_ = true;
    }
    wake_.notify_all();
    threads_.clear();  // joins
  }

 private:
  static void run_items(std::size_t n, const std::function<void(std::size_t)>& work) {
    for (std::size_t i = 0; i < n; ++i) work(i);
  }

  // Takes items of the current job until none are left; the first exception stops the job.
  void take_items() {
    try {
      for (std::size_t i = next_++; i < n_; i = next_++) (*work_)(i);
    } catch (...) {
      std::lock_guard lock(m_);
      if (!failure_) failure_ = std::current_exception();
      next_ = n_;
    }
  }

  void loop(int index) {
    std::uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock lock(m_);
        wake_.wait(lock, [&] { return stop_ || (generation_ != seen && index < helpers_); });
        if (stop_) return;
        seen = generation_;
      }
      take_items();
      std::lock_guard lock(m_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::mutex job_mutex_;  // one job at a time
  std::mutex m_;
  std::condition_variable wake_, done_;
  std::vector<std::jthread> threads_;
  const std::function<void(std::size_t)>* work_ = nullptr;
  std::size_t n_ = 0;
  std::atomic<std::size_t> next_{0};
  int helpers_ = 0, pending_ = 0;
  std::uint64_t generation_ = 0;
  std::exception_ptr failure_;
  bool stop_ = false;
};

}  // namespace

void for_each_concurrently(std::size_t n, int threads,
                           const std::function<void(std::size_t)>& work) {
  // Below this many items a thread's share costs more to hand out than it saves.
  constexpr std::size_t kMinItemsPerThread = 8;
  const std::size_t useful = std::max<std::size_t>(1, n / kMinItemsPerThread);
  const int count = static_cast<int>(std::min<std::size_t>(std::max(threads, 1), useful));
  if (count <= 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
    return;
  }
  WorkerPool::instance().run(n, count - 1, work);
}

std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m) {
  const std::vector<VertexHandle> live(m.vertices().begin(), m.vertices().end());
  return distance2_classes(m, live);
}

std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m,
                                                         std::span<const VertexHandle> vertices) {
  const auto items = disjoint_classes(vertices.size(), m.n_vertices(),
                                      [&](std::size_t i, std::vector<VertexHandle>& out) {
                                        out.push_back(vertices[i]);
                                        for (auto n : m.vv_range(vertices[i])) out.push_back(n);
                                      });
  std::vector<std::vector<VertexHandle>> classes;
  for (const auto& members : items) {
    classes.emplace_back();
    for (std::size_t i : members) classes.back().push_back(vertices[i]);
  }
  return classes;
}

int default_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace dynremesh
