#pragma once
// Triangles of M that cannot follow D (beyond the thesis' DCM, 3.2): where D turns back on
// itself within one edge length, e.g. a lip or rim thinner than L, a triangle of edge L bridges
// it with corners on both sheets. The per-corner fold test passes (each corner sits where D faces
// like the triangle), yet the triangle cuts through the rim and its middle lies nearest the
// opposing sheet: a fold-over in the quality report's sense (camelhead.off's lips, 0.004 thick
// at L = 0.012).
//
// The test reads C(Delta), the D faces the triangle covers in the parameter plane (thesis 3.1):
// only a triangle covering a D face that turns away from it (more than 75 degrees) is looked at
// further; every fold-over of camelhead and of the thin disc of the tests has such a face in
// C(Delta). That alone is common and harmless (D's own folded slivers, the far side of a sharp
// crease under a triangle spanning it: 11-130 faces with an opposing covered face on each of the
// other nine shared meshes after 5 iterations, none a fold-over), so the decisive test is the
// report's: the D face nearest to the centroid faces against the triangle. Nearest among C(Delta)
// alone found 3 of camelhead's 7 fold-overs (the middle of a triangle across a lip is often
// nearest to a face of the far sheet that the triangle does not cover), so the nearest face is
// D's, from an AABB tree built the first time a triangle is looked at further.
//
// Used two ways. Relaxation moves, flips and collapses that would make such a triangle are
// refused (relaxation.cpp, dcm.cpp), as the per-corner fold test refuses folds; this alone took
// camelhead and the thin disc to 0 fold-overs. And a DCM pass after the relaxation sweep splits
// the triangles that are there anyway (made by operations outside these checks, or there before
// RemeshParams::follow_thin_parts was turned on); on the benchmark it finds none once the
// refusals are in place.
#include <memory>
#include <mutex>
#include <span>

#include "core/aabb_tree.h"
#include "core/remesh_context.h"

namespace dynremesh {

// The point of D nearest to a point: an AABB tree over D, built at the first question (asked only
// for triangles whose C(Delta) holds a face turned away from them, and by the uniform
// refinement's last-resort projection) and refitted at the first question after D moved (a
// build takes 0.1-0.3 s on igea, a refit a few ms: each modeling update that asks no longer
// stalls). One per Remesher.
class DomainNearest {
 public:
  explicit DomainNearest(const Domain& d);
  ~DomainNearest();
  AabbTree::Hit closest_point(const Vec3& p);
  int nearest_face(const Vec3& p);
  // D's vertices moved (its connectivity never changes): refit before the next answer. Not while
  // moves are planned.
  void domain_moved() { stale_ = true; }

 private:
  const Domain& domain_;
  std::mutex mutex_;
  std::unique_ptr<AabbTree> tree_;
  bool stale_ = false;  // D moved since the tree was built or refitted
};

// True when triangle (a, b, c), covering the D faces `covered`, cannot follow D: the D face
// nearest to its centroid (ctx.nearest) faces against it (a negative dot of the normals; the
// quality report's fold-over). Asked only when a covered face turns away from the triangle, which
// is cheap to see and rare.
bool cannot_follow_domain(const RemeshContext& ctx, const Vec3& a, const Vec3& b, const Vec3& c,
                          std::span<const int> covered);

// The test for M face f with its C(Delta).
bool cannot_follow_domain(const RemeshContext& ctx, FaceHandle f);

// Whether the half-edge collapse h (from into to) leaves no surviving triangle that cannot follow
// D. A new triangle's C(Delta) is not known before the kept vertex is relaxed; it lies within
// the union of C(Delta) around `from` (the faces the collapse re-triangulates), which is used.
bool collapse_keeps_following(const RemeshContext& ctx, HalfedgeHandle h);

// Whether flipping e leaves both new triangles able to follow D. They lie within the pair's two
// C(Delta), whose union each of them gets (coverage.h), so that union is used.
bool flip_keeps_following(const RemeshContext& ctx, EdgeHandle e);

// The DCM pass: every triangle that cannot follow D has the edge with the most different D
// normals at its ends split (the new vertex on its parent and relaxed, as split_long_edges does,
// but without the refusals above, which would undo a split whose halves still bridge the rim;
// the next pass splits those), while the edge's halves stay above a floor (a fraction of
// eps_min) that bounds the refinement where D itself is folded.
void split_unfollowing_triangles(RemeshContext& ctx);

}  // namespace dynremesh
