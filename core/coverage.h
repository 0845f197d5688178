#pragma once
// C(Delta) (thesis 3.1): for every triangle of M, the set of domain triangles it covers in the
// parameter plane, and the 3D area of D under it. The area weights of the relaxation operator
// come from here. Kept up to date as a Hub client: moves recompute the 1-ring in the vertex's
// local parameterization; splits, collapses and flips reassign sets as the thesis describes (3.2).
//
// Beyond the thesis: A(Delta) is the area of D actually under Delta (domain triangles clipped to
// Delta in the parameter plane), not the whole area of every touched domain triangle, so the
// weights do not jump when a corner of Delta crosses a domain edge.
#include <boost/container/small_vector.hpp>
#include <cstdint>
#include <iterator>
#include <span>
#include <utility>
#include <vector>

#include "core/dynamic.h"
#include "core/local_param.h"

namespace dynremesh {

// GCC 12 warns (-Wstringop-overread) in the implicit move of Coverage, inside boost's
// small_vector<double> move of an inline buffer (shares), unable to see that the element count
// fits the buffer it came from: a false positive of the inlined boost code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
#endif
struct Coverage {
  // C(Delta): D faces, sorted. Inline storage: at the usual resolution a triangle of M covers a
  // handful of domain triangles, and this set is rebuilt on every move.
  boost::container::small_vector<int, 8> faces;
  double area = 0;  // 3D area of D covered by Delta
  // Parallel to faces: the fraction of each D face's area under Delta in the map it was measured
  // in, so area = sum of D area x share. When D moves under a kept map, the area it would measure
  // again there is that sum over the new D areas (CoverageStore::rescale), with no clipping.
  // Merges (collapses, flips) and splits combine shares as they combine areas.
  boost::container::small_vector<double, 8> shares;
};
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif

// Measures the coverage of the parameter triangle `tri` in `param`. Returns the fraction of the
// triangle's parameter area that lies inside the local domain (1 when the domain covers it).
double measure_coverage(const Domain& d, const LocalParam& param, const Vec2 (&tri)[3],
                        Coverage& out);
// Local faces of a map to measure triangles against, with their corners and boxes fetched once:
// a moved 1-ring's triangles share one search of the map and one read of each face near it
// (the map stores no boxes: LocalParam::box).
struct CoverageCandidates {
  std::vector<int> faces;  // ascending local face indices
  std::vector<std::array<Vec2, 3>> corners;
  std::vector<std::array<double, 4>> boxes;
  // The faces of `param` whose box overlaps `box` (LocalParam::faces_near).
  void find(const LocalParam& param, const std::array<double, 4>& box);
  // Exactly these faces (ascending).
  void assign(const LocalParam& param, std::span<const int> local_faces);
};
// The same, testing only `candidates` (a superset of the faces whose box overlaps the
// triangle's, e.g. those near a whole 1-ring's box). Same result, bit for bit.
double measure_coverage(const Domain& d, const LocalParam& param, const Vec2 (&tri)[3],
                        const CoverageCandidates& candidates, Coverage& out);

class CoverageStore : public InfoBase {
 public:
  explicit CoverageStore(Mesh& mesh);
  ~CoverageStore() override;

  const Coverage& coverage(FaceHandle f) const { return mesh_.property(prop_, f); }
  void set(FaceHandle f, Coverage c) {
    mesh_.property(area_, f) = c.area;
    mesh_.property(prop_, f) = std::move(c);
    mesh_.property(over_moved_, f) = 0;
  }
  // Sum of A over the faces around v: the relaxation weight of neighbour v.
  double ring_area(VertexHandle v) const;
  double area(FaceHandle f) const { return mesh_.property(area_, f); }  // A of f alone
  // C(Delta) of all faces around v, merged (seeds of v's minimal local domain).
  void ring_faces(VertexHandle v, boost::container::small_vector_base<int>& out) const;

  // The moved vertex's faces get the coverage the relaxation measured (pending_ is filled by it
  // just before Dynamic::move).
  // The sets are moved from `pending` into a buffer kept between moves, and from there into the
  // faces: a move happens for every vertex every iteration, and copies cost an allocation each.
  void set_pending(std::span<std::pair<FaceHandle, Coverage>> pending) {
    pending_.assign(std::make_move_iterator(pending.begin()),
                    std::make_move_iterator(pending.end()));
  }
  void post_move(const OpData& d) override;
  bool pre_split(const OpData& d) override;
  void post_split(const OpData& d) override;
  bool pre_collapse(const OpData& d) override;
  void post_collapse(const OpData& d) override;
  bool pre_flip(const OpData& d) override;
  void post_flip(const OpData& d) override;
  void post_face_split(const OpData& d) override;
  // D moved: the areas of the M faces over a moved D face are stale. They are listed for the
  // owner to measure again (measuring needs a parameterization, which the store does not own).
  void domain_moved(const DomainChange& change) override;
  std::vector<FaceHandle> take_stale() { return std::exchange(stale_, {}); }
  // A stale face's area from its shares and D's current areas: exactly what measuring it again in
  // the map it was measured in would give (a domain move leaves maps' 2D positions alone).
  // Returns false (nothing changed) when the face has no shares to go by.
  bool rescale(FaceHandle f, const Domain& d);
  // Collapses and flips give faces the union of the sets they replace: a superset of C(Delta)
  // that the relaxation of the kept vertex normally refines at once. Without that relaxation
  // (RemeshParams::relax_after_collapse off) the unions compound over a pass and every local
  // map must hold them; with tracking on, such faces are listed for the owner to measure.
  void track_merged(bool on) { track_merged_ = on; }
  // While paused, operations leave every face's set as it was (stale): for a run of operations
  // that reads no C(Delta) and after which the owner measures every face again (quadric
  // coarsening: bunny to 300 faces merged ever larger unions in ~35k collapses, a fifth of the
  // coarsening's time, all thrown away by the measurement after it). Resume before measuring.
  void pause() { paused_ = true; }
  void resume() { paused_ = false; }
  std::vector<FaceHandle> take_merged() { return std::exchange(merged_, {}); }

 private:
  Mesh& mesh_;
  OpenMesh::FPropHandleT<Coverage> prop_;
  // Each face's A again, densely: ring_area (every relaxation weight) reads 36 of them per move,
  // and in the sets' own array (~150 bytes a face) nearly every one missed the cache.
  OpenMesh::FPropHandleT<double> area_;
  // Whether the face's set holds a face of the moved set m (DomainChange::moved_set): m when it
  // does, -m when it does not, 0 when not known (the set changed since): a drag's moves then
  // read only the sets that changed since the last one, not every face's set behind a pointer.
  OpenMesh::FPropHandleT<std::int64_t> over_moved_;
  std::vector<std::pair<FaceHandle, Coverage>> pending_;
  std::array<Coverage, 2> saved_;  // coverage of the faces an operation replaces
  std::vector<FaceHandle> stale_;
  bool track_merged_ = false;
  std::vector<FaceHandle> merged_;
  bool paused_ = false;
};

}  // namespace dynremesh
