#include "core/param_cache.h"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "core/parallel_for.h"

namespace dynremesh {

LocalParamCache::LocalParamCache(Mesh& mesh, const Domain& domain, LocalParamOptions options)
    : mesh_(mesh), domain_(domain), options_(options) {
  mesh_.add_property(prop_, "local_param");
}

LocalParamCache::~LocalParamCache() { mesh_.remove_property(prop_); }

bool LocalParamCache::serves(const LocalParam& param, std::span<const int> start,
                             std::span<const int> required,
                             std::span<const LinkPoint> points) const {
  for (int f : required)
    if (!param.contains_face(f)) return false;
  for (int f : start)
    if (!param.contains_face(f)) return false;
  for (const auto& lp : points)
    if (!param.map(domain_, lp)) return false;
  return true;
}

bool LocalParamCache::FailedRequest::same(const Vec3& c, std::span<const int> s,
                                          std::span<const int> r, std::span<const LinkPoint> p,
                                          bool circle) const {
  auto same_link = [](const LinkPoint& a, const LinkPoint& b) {
    return a.face == b.face && a.bary == b.bary;
  };
  return circle == circle_boundary && c == center && std::ranges::equal(s, start) &&
         std::ranges::equal(r, required) && std::ranges::equal(p, points, same_link);
}

const LocalParam* LocalParamCache::get(VertexHandle v, const Vec3& center,
                                       std::span<const int> start, std::span<const int> required,
                                       std::span<const LinkPoint> points, bool force_rebuild,
                                       ParamCacheStats& stats) {
  if (fixed_ && serves(*fixed_, start, required, points)) {
    ++stats.hits;
    ++stats.fixed_hits;
    return fixed_.get();
  }
  Entry& entry = mesh_.property(prop_, v);
  if (entry.param && !force_rebuild && serves(*entry.param, start, required, points)) {
    ++stats.hits;
    return entry.param.get();
  }
  ++stats.misses;
  LocalParamOptions opt = options_;
  opt.circle_boundary = entry.failures >= kCircleAfterFailures;
  // When rebuilding because the old map was too small, keep its faces: the new map must contain
  // them (the thesis only ever adds domain triangles to a vertex's local domain).
  std::vector<int> needed(required.begin(), required.end());
  if (entry.param && force_rebuild) {
    for (int f : entry.param->faces()) {
      needed.push_back(f);
      for (int k = 0; k < 3; ++k)
        if (int g = domain_.neighbor(f, k); g >= 0) needed.push_back(g);
    }
  }
  if (entry.failed && entry.failed->same(center, start, needed, points, opt.circle_boundary)) {
    ++stats.failures;
    ++stats.repeated_failures;
    ++entry.failures;
    return nullptr;
  }
  const bool circle_requested = opt.circle_boundary;
  // Beyond the thesis, which waits for repeated failures, a map that folds is retried with the
  // circle boundary at once (LocalParamOptions::circle_on_first_fold). It is always one-to-one,
  // and a vertex left standing while its neighbours move is a sliver in the making.
  auto result = build_local_param(domain_, center, start, needed, points, opt);
  if (result.circle_after_fold) ++stats.circle_fallbacks;
  if (!result.param) {
    spdlog::trace("local parameterization of vertex {} failed: status {}, {} required faces",
                  v.idx(), static_cast<int>(result.status), needed.size());
    ++stats.failures;
    ++entry.failures;
    entry.failed = std::make_shared<const FailedRequest>(
        FailedRequest{center, std::vector<int>(start.begin(), start.end()), std::move(needed),
                      std::vector<LinkPoint>(points.begin(), points.end()), circle_requested});
    return nullptr;
  }
  entry.failed.reset();
  entry.failures = 0;
  entry.param = std::move(result.param);
  return entry.param.get();
}

void LocalParamCache::post_split(const OpData& d) {
  mesh_.property(prop_, d.new_vertex) = Entry{mesh_.property(prop_, d.vertex).param, 0, {}};
}

void LocalParamCache::post_collapse(const OpData& d) { drop(d.vertex); }

void LocalParamCache::post_face_split(const OpData& d) {
  mesh_.property(prop_, d.new_vertex) = Entry{};
}

void LocalParamCache::domain_moved(const DomainChange& change) {
  // A map is a flattening of D's geometry when it was built. Its 2D positions stay a fold-free,
  // one-to-one map of the same faces after they move (the map is piecewise linear per face and
  // D's connectivity is fixed), and nothing in it depends on D's 3D positions besides the edge
  // lengths it remembers; what degrades is its fitness, the distortion between a moved face and
  // its 2D triangle. So a map is kept while its faces' strain since it was built stays within
  // keep_strain (a rigid motion: always) and rebuilt beyond it. Shared maps are tested once per
  // holder (cheap: a map holds a few dozen faces, and only its moved faces are measured).
  const double tolerance = options_.keep_strain;
  auto fits = [&](const LocalParam& param) {
    for (int i = 0; i < param.num_faces(); ++i) {
      const int f = param.domain_face(i);
      if (change.changed(f) && !strain_within(domain_.squared_edge_lengths(f),
                                              param.built_lengths(domain_, i), tolerance))
        return false;
    }
    return true;
  };
  // The verdicts read only (each its own vertex's entry), so they are worked out in chunks on
  // the change's threads; the entries change afterwards, in vertex order.
  enum Verdict : char { Untouched, Kept, Dropped };
  const std::size_t n = mesh_.n_vertices();
  std::vector<char> verdict(n, Untouched);
  for_each_chunk(n, 4096, change.threads, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const Entry& entry = mesh_.property(prop_, VertexHandle(int(i)));
      if (!entry.param) continue;
      const auto& faces = entry.param->faces();
      if (std::none_of(faces.begin(), faces.end(), [&](int f) { return change.changed(f); }))
        continue;
      verdict[i] = tolerance >= 0 && fits(*entry.param) ? Kept : Dropped;
    }
  });
  for (auto v : mesh_.vertices()) {
    Entry& entry = mesh_.property(prop_, v);
    entry.failed.reset();  // built on D's old geometry
    if (verdict[v.idx()] == Kept) ++stats_.kept_maps;
    if (verdict[v.idx()] != Dropped) continue;
    entry = Entry{};  // also forgets a failed request: D moved
    ++stats_.dropped_maps;
  }
}

}  // namespace dynremesh
