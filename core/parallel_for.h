#pragma once
// Independent work items on the machine's cores: a pool of threads kept for the life of the
// process (relaxation classes, the active set's probe, C(Delta) measurement, the quality
// report's distances, the service's frame figures). Results must not depend on the thread
// count: callers give each item its own output and combine them in item order.
#include <atomic>
#include <cstddef>
#include <functional>
#include <thread>

namespace dynremesh {

// Calls work(i) for every i in [0, n), on up to `threads` threads (the caller's among them;
// threads <= 1 or a small n: all on the caller's). Work items must be independent. An exception
// thrown by a work item is rethrown here after every thread has finished.
void for_each_concurrently(std::size_t n, int threads,
                           const std::function<void(std::size_t)>& work);

// Splits [0, n) into consecutive chunks of `chunk` ids (the last may be shorter) and calls
// work(c, begin, end) for chunk c = [begin, end) through for_each_concurrently: for scans of
// many cheap items (every vertex or face of M), where one item per call would cost more to hand
// out than it does. Callers that collect results keep one list per chunk and join them in chunk
// order, which is id order.
void for_each_chunk(
    std::size_t n, std::size_t chunk, int threads,
    const std::function<void(std::size_t c, std::size_t begin, std::size_t end)>& work);

// Calls work(i) for every i in [0, n) on up to `threads` threads, one item per thread at a time,
// however few the items: for a handful of long, independent tasks (the parts of a relaxation
// sweep), which for_each_concurrently would keep on the caller's thread.
void run_tasks_concurrently(std::size_t n, int threads,
                            const std::function<void(std::size_t)>& work);

// The thread count a `threads` option of 0 stands for: the machine's hardware threads (at least
// 1).
int default_threads(int threads);

// A lock for very short critical sections between the few threads of one job (a relaxation
// part's move made through Dynamic, about a microsecond): it spins instead of sleeping, since a
// futex sleep and wake cost several times the section. It yields while it spins, so a holder the
// OS preempted (more threads than cores: the pipelined edit) gets its core back.
class SpinLock {
 public:
  void lock() {
    while (flag_.exchange(true, std::memory_order_acquire))
      while (flag_.load(std::memory_order_relaxed)) std::this_thread::yield();
  }
  void unlock() { flag_.store(false, std::memory_order_release); }

 private:
  std::atomic<bool> flag_{false};
};

}  // namespace dynremesh
