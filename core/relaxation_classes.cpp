#include "core/relaxation_classes.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>

namespace dynremesh {

std::vector<std::vector<VertexHandle>> distance2_classes(const Mesh& m) {
  std::vector<int> colour(m.n_vertices(), -1);
  std::vector<int> seen_by;  // per class: the last vertex that found it taken
  std::vector<std::vector<VertexHandle>> classes;
  for (auto v : m.vertices()) {
    auto mark = [&](VertexHandle u) {
      const int c = colour[u.idx()];
      if (c >= 0) seen_by[c] = v.idx();
    };
    for (auto n : m.vv_range(v)) {
      mark(n);
      for (auto nn : m.vv_range(n)) mark(nn);
    }
    int c = 0;
    while (c < static_cast<int>(classes.size()) && seen_by[c] == v.idx()) ++c;
    if (c == static_cast<int>(classes.size())) {
      classes.emplace_back();
      seen_by.push_back(-1);
    }
    colour[v.idx()] = c;
    classes[c].push_back(v);
  }
  return classes;
}

std::vector<std::vector<std::size_t>> disjoint_classes(
    std::size_t n, std::size_t num_vertices,
    const std::function<void(std::size_t, std::vector<VertexHandle>&)>& core) {
  std::vector<std::vector<int>> taken(num_vertices);  // per vertex: the classes holding it
  std::vector<std::size_t> seen_by;                   // per class: the last item that met it
  std::vector<std::vector<std::size_t>> classes;
  std::vector<VertexHandle> vertices;
  for (std::size_t i = 0; i < n; ++i) {
    vertices.clear();
    core(i, vertices);
    for (auto v : vertices)
      for (int c : taken[v.idx()]) seen_by[c] = i;
    std::size_t c = 0;
    while (c < classes.size() && seen_by[c] == i) ++c;
    if (c == classes.size()) {
      classes.emplace_back();
      seen_by.push_back(n);  // no item yet
    }
    classes[c].push_back(i);
    for (auto v : vertices) taken[v.idx()].push_back(static_cast<int>(c));
  }
  return classes;
}

void for_each_concurrently(std::size_t n, int threads,
                           const std::function<void(std::size_t)>& work) {
  // Below this many items a thread's start costs more than it saves.
  constexpr std::size_t kMinItemsPerThread = 8;
  const std::size_t useful = std::max<std::size_t>(1, n / kMinItemsPerThread);
  const int count = static_cast<int>(std::min<std::size_t>(std::max(threads, 1), useful));
  if (count <= 1) {
    for (std::size_t i = 0; i < n; ++i) work(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto run = [&] {
    try {
      for (std::size_t i = next++; i < n; i = next++) work(i);
    } catch (...) {
      const std::lock_guard lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = n;  // the others stop at their next item
    }
  };
  std::vector<std::jthread> helpers;
  for (int t = 1; t < count; ++t) helpers.emplace_back(run);
  run();
  helpers.clear();  // joins
  if (failure) std::rethrow_exception(failure);
}

int default_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace dynremesh
