#pragma once
// The cache of local parameterizations (thesis 3.1): each vertex of M keeps the map it was last
// relaxed in, and a new one is built only when the vertex needs domain triangles the cached map
// does not contain. A Hub client: a split vertex inherits its parent's map (it sits on the
// parent), a removed vertex drops its map.
#include <vector>

#include "core/dynamic.h"
#include "core/local_param.h"

namespace dynremesh {

struct ParamCacheStats {
  std::size_t hits = 0, misses = 0, failures = 0, circle_fallbacks = 0;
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
                        bool force_rebuild = false);
  void drop(VertexHandle v) { mesh_.property(prop_, v).param.reset(); }

  const ParamCacheStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

  void post_split(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  void post_face_split(const OpData& d) override;

  static constexpr int kCircleAfterFailures = 3;

 private:
  struct Entry {
    LocalParamPtr param;
    int failures = 0;
  };
  Mesh& mesh_;
  const Domain& domain_;
  LocalParamOptions options_;
  OpenMesh::VPropHandleT<Entry> prop_;
  ParamCacheStats stats_;
};

}  // namespace dynremesh
