#include "core/param_cache.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "core/parallel_for.h"

namespace dynremesh {

LocalParamCache::LocalParamCache(Mesh& mesh, const Domain& domain, LocalParamOptions options)
    : mesh_(mesh), domain_(domain), options_(options) {
  mesh_.add_property(prop_, "local_param");
  mesh_.add_property(signature_, "local_param_patches");
}

LocalParamCache::~LocalParamCache() {
  mesh_.remove_property(signature_);
  mesh_.remove_property(prop_);
}

void LocalParamCache::sign(VertexHandle v) {
  const Entry& entry = mesh_.property(prop_, v);
  mesh_.property(signature_, v) =
      entry.param ? signature_of(domain_, *entry.param) : PatchSignature{};
}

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
  sign(v);
  return entry.param.get();
}

void LocalParamCache::post_split(const OpData& d) {
  mesh_.property(prop_, d.new_vertex) = Entry{mesh_.property(prop_, d.vertex).param, 0, {}};
  mesh_.property(signature_, d.new_vertex) = mesh_.property(signature_, d.vertex);
}

void LocalParamCache::post_collapse(const OpData& d) { drop(d.vertex); }

void LocalParamCache::post_face_split(const OpData& d) {
  mesh_.property(prop_, d.new_vertex) = Entry{};
  mesh_.property(signature_, d.new_vertex) = PatchSignature{};
}

namespace {
// What a move did to each patch of D (Domain::patch): none, all or some of its faces moved, and
// the largest growth (Domain::last_growth) of a moved face in it.
struct PatchMoves {
  enum State : char { None, All, Some };
  std::vector<char> state;
  std::vector<double> growth;
  double any_growth = 1.0;  // over all moved faces

  PatchMoves(const Domain& d, const std::vector<int>& changed)
      : state(d.num_patches(), None), growth(d.num_patches(), 1.0) {
    std::vector<int> moved(d.num_patches(), 0);
    for (int f : changed) {
      const int p = d.patch(f);
      ++moved[p];
      growth[p] = std::max(growth[p], d.last_growth(f));
      any_growth = std::max(any_growth, d.last_growth(f));
    }
    for (int p = 0; p < d.num_patches(); ++p)
      if (moved[p] > 0) state[p] = moved[p] == d.patch_size(p) ? All : Some;
  }
};
}  // namespace

LocalParamCache::PatchSignature LocalParamCache::signature_of(const Domain& d,
                                                              const LocalParam& param) {
  PatchSignature s;
  std::size_t n = 0;
  for (int f : param.faces()) {
    const int p = d.patch(f);
    if (std::find(s.ids.begin(), s.ids.begin() + n, p) != s.ids.begin() + n) continue;
    if (n == s.ids.size()) return PatchSignature{{PatchSignature::kMany, -1, -1, -1}, 0};
    s.ids[n++] = p;
  }
  return s;
}

double LocalParamCache::headroom_of(const LocalParam& param) const {
  double room = HUGE_VAL;
  for (int i = 0; i < param.num_faces(); ++i)
    room = std::min(room, strain_headroom(domain_.squared_edge_lengths(param.domain_face(i)),
                                          param.built_lengths(domain_, i), options_.keep_strain));
  return room;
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
  // Most maps are judged without reading them (a drag's update otherwise read the face list of
  // every map of M, behind two pointers: most of the cache's part of the update). Whether a map
  // holds a moved face: not when no patch it touches moved; surely when each moved whole or not
  // at all; and as found when it was last read, when the same faces moved then (a drag moves its
  // region every time). Whether it is still within the tolerance: surely when its headroom
  // (strain_headroom over its faces, a factor) divided by the largest growth in its patches is
  // above 1, with a margin far beyond rounding; that quotient bounds its headroom after the
  // move. Any other map is read and judged face by face, as always, and its headroom worked out
  // again. Either way the verdicts are those of judging every map face by face.
  constexpr double kMargin = 1e-9;
  const PatchMoves moves(domain_, change.changed_faces);
  enum Verdict : char { Untouched, Kept, Dropped };
  const std::size_t n = mesh_.n_vertices();
  std::vector<char> verdict(n, Untouched);
  for_each_chunk(n, 4096, change.threads, [&](std::size_t, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const VertexHandle v(static_cast<int>(i));
      PatchSignature& sig = mesh_.property(signature_, v);
      const bool known = change.moved_set != 0 && sig.holds_set == change.moved_set;
      if (known && !sig.holds) continue;
      bool read = sig.ids[0] == PatchSignature::kMany, any_moved = read;
      double growth = moves.any_growth;
      if (!read) {
        growth = 1.0;
        for (int p : sig.ids) {
          if (p < 0) break;
          read = read || moves.state[p] == PatchMoves::Some;
          any_moved = any_moved || moves.state[p] != PatchMoves::None;
          growth = std::max(growth, moves.growth[p]);
        }
      }
      if (!any_moved) continue;  // no face of the map moved (or there is no map)
      if ((known || !read) && tolerance >= 0 && sig.headroom / growth > 1 + kMargin) {
        sig.headroom /= growth;
        verdict[i] = Kept;
        continue;
      }
      const Entry& entry = mesh_.property(prop_, v);
      if (!entry.param) continue;
      const auto& faces = entry.param->faces();
      sig.holds_set = change.moved_set;
      sig.holds = std::any_of(faces.begin(), faces.end(), [&](int f) { return change.changed(f); });
      if (!sig.holds) continue;
      // One pass for the headroom; a map inside the band by its bounds alone is within the
      // tolerance (strain_within decides so too), and only maps near it are judged face by face.
      const double room = tolerance >= 0 ? headroom_of(*entry.param) : 0.0;
      verdict[i] = tolerance >= 0 && (room > 1 || fits(*entry.param)) ? Kept : Dropped;
      sig.headroom = verdict[i] == Kept ? room : 0.0;
    }
  });
  for (auto v : mesh_.vertices()) {
    Entry& entry = mesh_.property(prop_, v);
    entry.failed.reset();  // built on D's old geometry
    if (verdict[v.idx()] == Kept) ++stats_.kept_maps;
    if (verdict[v.idx()] != Dropped) continue;
    entry = Entry{};  // also forgets a failed request: D moved
    mesh_.property(signature_, v) = PatchSignature{};
    ++stats_.dropped_maps;
  }
}

}  // namespace dynremesh
