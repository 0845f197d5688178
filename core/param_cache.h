#pragma once
// The cache of local parameterizations (thesis 3.1): each vertex of M keeps the map it was last
// relaxed in, and a new one is built only when the vertex needs domain triangles the cached map
// does not contain. A Hub client: a split vertex inherits its parent's map (it sits on the
// parent), a removed vertex drops its map, and when D moves (an edit) a map holding a moved face
// is kept while its faces' strain stays within LocalParamOptions::keep_strain and dropped beyond
// it: its 2D positions are still a valid (fold-free, one-to-one) map of the moved faces, only
// its distortion grows with their change of shape (none for a rigid motion).
//
// A fixed map (thesis 4.4.5, approach 2: one parameterization of the modeling region, computed
// before the edits) is tried first for every vertex and is kept when D moves: its 2D positions
// are the point of it.
#include <array>
#include <cstdint>
#include <vector>

#include "core/dynamic.h"
#include "core/local_param.h"

namespace dynremesh {

struct ParamCacheStats {
  std::size_t hits = 0, misses = 0, failures = 0, circle_fallbacks = 0;
  std::size_t fixed_hits = 0;         // served by the fixed map
  std::size_t repeated_failures = 0;  // failures answered from the vertex's last failed request
  std::size_t dropped_maps = 0;       // maps dropped because D strained them too much
  std::size_t kept_maps = 0;          // maps holding a moved face, kept (strain within tolerance)

  ParamCacheStats& operator+=(const ParamCacheStats& o) {
    hits += o.hits;
    misses += o.misses;
    failures += o.failures;
    circle_fallbacks += o.circle_fallbacks;
    fixed_hits += o.fixed_hits;
    repeated_failures += o.repeated_failures;
    dropped_maps += o.dropped_maps;
    kept_maps += o.kept_maps;
    return *this;
  }
};

class LocalParamCache : public InfoBase {
 public:
  LocalParamCache(Mesh& mesh, const Domain& domain, LocalParamOptions options);
  ~LocalParamCache() override;

  // A map of the local domain for v that contains all `required` faces and maps all `points`
  // (v's neighbours). `start` are the faces
  // holding v (D_L^v). Returns nullptr when no valid map could be built this time; after
  // `kCircleAfterFailures` failures in a row the boundary is mapped to a circle.
  const LocalParam* get(VertexHandle v, const Vec3& center, std::span<const int> start,
                        std::span<const int> required, std::span<const LinkPoint> points,
                        bool force_rebuild = false) {
    return get(v, center, start, required, points, force_rebuild, stats_);
  }
  // The same, counting into `stats` instead of the cache's own figures (add_stats adds them).
  // It reads and writes only v's entry, so it may run concurrently for distinct vertices while
  // nothing changes M (the concurrent relaxation: relaxation.h, plan_relax), each call with
  // stats of its own.
  const LocalParam* get(VertexHandle v, const Vec3& center, std::span<const int> start,
                        std::span<const int> required, std::span<const LinkPoint> points,
                        bool force_rebuild, ParamCacheStats& stats);
  // v's cached map, if any (for tests and tools).
  LocalParamPtr cached(VertexHandle v) const { return mesh_.property(prop_, v).param; }
  void drop(VertexHandle v) {
    mesh_.property(prop_, v).param.reset();
    mesh_.property(signature_, v) = PatchSignature{};
  }
  // Installs (or with nullptr removes) the fixed map.
  void set_fixed(LocalParamPtr param) { fixed_ = std::move(param); }
  const LocalParam* fixed() const { return fixed_.get(); }

  const ParamCacheStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }
  void add_stats(const ParamCacheStats& s) { stats_ += s; }

  void post_split(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  void post_face_split(const OpData& d) override;
  void domain_moved(const DomainChange& change) override;

  static constexpr int kCircleAfterFailures = 3;

 private:
  // The inputs of a build that failed. Building is a function of them (and of D, which a
  // domain move changes: it drops the record), so the same request fails again: on a coarse M,
  // where many rings span no disk of D, vertices whose surroundings did not change were asking
  // for the same failing map every iteration, growing it face by face each time.
  struct FailedRequest {
    Vec3 center;
    std::vector<int> start, required;
    std::vector<LinkPoint> points;
    bool circle_boundary = false;
    bool same(const Vec3& c, std::span<const int> s, std::span<const int> r,
              std::span<const LinkPoint> p, bool circle) const;
  };
  struct Entry {
    LocalParamPtr param;
    int failures = 0;
    std::shared_ptr<const FailedRequest> failed;
  };
  // Beside each vertex's entry, contiguous: the D patches (Domain::patch) its map holds faces
  // of, up to four (kMany: more; none: no map), and a lower bound on the map's strain headroom
  // (strain_headroom, over all its faces; 0: not known), so that a move of D judges most maps
  // without reading them (domain_moved).
  struct PatchSignature {
    static constexpr int kMany = -2;
    std::array<int, 4> ids = {-1, -1, -1, -1};
    double headroom = 0;
    // Whether the map holds a face of the moved set holds_set (DomainChange::moved_set; 0: not
    // known).
    std::uint64_t holds_set = 0;
    bool holds = false;
  };
  static PatchSignature signature_of(const Domain& d, const LocalParam& param);
  void sign(VertexHandle v);  // v's signature from its entry, headroom not known
  double headroom_of(const LocalParam& param) const;

  Mesh& mesh_;
  const Domain& domain_;
  LocalParamOptions options_;
  bool serves(const LocalParam& param, std::span<const int> start, std::span<const int> required,
              std::span<const LinkPoint> points) const;

  OpenMesh::VPropHandleT<Entry> prop_;
  OpenMesh::VPropHandleT<PatchSignature> signature_;
  LocalParamPtr fixed_;
  ParamCacheStats stats_;
};

}  // namespace dynremesh
