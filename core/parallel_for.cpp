#include "core/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace dynremesh {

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

void for_each_chunk(std::size_t n, std::size_t chunk, int threads,
                    const std::function<void(std::size_t, std::size_t, std::size_t)>& work) {
  if (chunk == 0) throw std::invalid_argument("for_each_chunk: the chunk size must be positive");
  for_each_concurrently((n + chunk - 1) / chunk, threads,
                        [&](std::size_t c) { work(c, c * chunk, std::min(n, (c + 1) * chunk)); });
}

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

void run_tasks_concurrently(std::size_t n, int threads,
                            const std::function<void(std::size_t)>& work) {
  const int count = static_cast<int>(std::min<std::size_t>(std::max(threads, 1), n));
  if (count <= 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
    return;
  }
  WorkerPool::instance().run(n, count - 1, work);
}

int default_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace dynremesh
