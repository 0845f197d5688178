#include "core/fold_split.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/container/small_vector.hpp>
#include <limits>
#include <vector>

#include "core/active_elements.h"
#include "core/dcm.h"
#include "core/geometry.h"

namespace dynremesh {

// Edges are split while their halves stay at least this fraction of eps_min long. A rim thinner
// than about a fifth of L needs more than M at L can give anyway; the floor stops the refinement
// where D's own folded slivers (block.obj, bunny.off) sit under a triangle.
constexpr double kFoldSplitFloor = 0.25;

DomainNearest::DomainNearest(const Domain& d) : domain_(d) {}
DomainNearest::~DomainNearest() = default;

AabbTree::Hit DomainNearest::closest_point(const Vec3& p) {
  const AabbTree* tree = nullptr;
  {
    // Moves are planned concurrently (relaxation_classes.h): the first question builds the tree.
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!tree_)
      tree_ = std::make_unique<AabbTree>(domain_.mesh());
    else if (stale_)
      tree_->refit(domain_.mesh());
    stale_ = false;
    tree = tree_.get();
  }
  return tree->closest_point(p);
}

int DomainNearest::nearest_face(const Vec3& p) {
  const AabbTree::Hit hit = closest_point(p);
  return hit.face.is_valid() ? hit.face.idx() : -1;
}

// The selection: some covered D face is more than 75 degrees from the triangle's normal. A
// triangle standing across a rim, corners on both sheets and its normal along the rim's, is
// nearly perpendicular to both sheets (0.0-0.1 on the thin disc of the tests) and its middle's
// nearest face is a sheet's, at a dot product just below 0: a report fold-over that a selection
// by opposing faces (below 0) misses.
constexpr double kTurnsAway = 0.2588190451;  // cos 75 degrees

bool cannot_follow_domain(const RemeshContext& ctx, const Vec3& a, const Vec3& b, const Vec3& c,
                          std::span<const int> covered) {
  Vec3 n = triangle_normal_unnormalized(a, b, c);
  const double length = n.norm();
  if (!(length > 0)) return false;  // degenerate (a split vertex on its parent): the fold test's
  n /= length;
  const auto opposes = [&](int g) { return OpenMesh::dot(n, ctx.domain.normal(g)) < 0; };
  const auto turns_away = [&](int g) {
    return OpenMesh::dot(n, ctx.domain.normal(g)) < kTurnsAway;
  };
  if (std::none_of(covered.begin(), covered.end(), turns_away)) return false;  // the common case
  const int nearest = ctx.nearest->nearest_face((a + b + c) / 3.0);
  return nearest >= 0 && opposes(nearest);
}

bool cannot_follow_domain(const RemeshContext& ctx, FaceHandle f) {
  const auto p = face_corners(ctx.mesh, f);
  const auto& covered = ctx.coverage.coverage(f).faces;
  return cannot_follow_domain(ctx, p[0], p[1], p[2], {covered.data(), covered.size()});
}

bool collapse_keeps_following(const RemeshContext& ctx, HalfedgeHandle h) {
  if (!ctx.follows_thin_parts()) return true;
  const Mesh& m = ctx.mesh;
  const VertexHandle from = m.from_vertex_handle(h), to = m.to_vertex_handle(h);
  boost::container::small_vector<int, 64> covered;
  ctx.coverage.ring_faces(from, covered);  // duplicates do not change the nearest face
  const Vec3& pt = m.point(to);
  for (auto hh : m.voh_range(from)) {
    if (m.is_boundary(hh)) continue;
    const VertexHandle a = m.to_vertex_handle(hh);
    const VertexHandle b = m.to_vertex_handle(m.next_halfedge_handle(hh));
    if (a == to || b == to) continue;
    if (cannot_follow_domain(ctx, pt, m.point(a), m.point(b), {covered.data(), covered.size()}))
      return false;
  }
  return true;
}

bool flip_keeps_following(const RemeshContext& ctx, EdgeHandle e) {
  if (!ctx.follows_thin_parts()) return true;
  const Mesh& m = ctx.mesh;
  const auto h = m.halfedge_handle(e, 0), o = m.opposite_halfedge_handle(h);
  const auto& c0 = ctx.coverage.coverage(m.face_handle(h)).faces;
  const auto& c1 = ctx.coverage.coverage(m.face_handle(o)).faces;
  boost::container::small_vector<int, 64> covered(c0.begin(), c0.end());
  covered.insert(covered.end(), c1.begin(), c1.end());
  // (a, b, c) and (b, a, d) become (c, a, d) and (c, d, b).
  const Vec3& a = m.point(m.from_vertex_handle(h));
  const Vec3& b = m.point(m.to_vertex_handle(h));
  const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
  const Vec3& d = m.point(m.to_vertex_handle(m.next_halfedge_handle(o)));
  const std::span<const int> s(covered.data(), covered.size());
  return !cannot_follow_domain(ctx, c, a, d, s) && !cannot_follow_domain(ctx, c, d, b, s);
}

namespace {
// The edge of f whose ends see the most different D normals: the one that crosses the rim.
// Ties go to the first edge in f's order.
EdgeHandle edge_across(const RemeshContext& ctx, FaceHandle f) {
  EdgeHandle chosen;
  double lowest = std::numeric_limits<double>::infinity();
  for (auto h : ctx.mesh.fh_range(f)) {
    const double agreement = OpenMesh::dot(ctx.domain_normal(ctx.mesh.from_vertex_handle(h)),
                                           ctx.domain_normal(ctx.mesh.to_vertex_handle(h)));
    if (agreement < lowest) lowest = agreement, chosen = ctx.mesh.edge_handle(h);
  }
  return chosen;
}

bool long_enough(const RemeshContext& ctx, EdgeHandle e) {
  return ctx.mesh.calc_edge_length(e) >
         2 * kFoldSplitFloor * ctx.params.targets.eps_min * edge_scale(ctx, e);
}
}  // namespace

void split_unfollowing_triangles(RemeshContext& ctx) {
  if (!ctx.params.follow_thin_parts) return;
  // Find them first, then split: a split relaxes its new vertex and flip-tests around it, which
  // changes the faces next to it, so each is tested again when its turn comes.
  std::vector<FaceHandle> found;
  for (int i : pass_faces(ctx, ctx.mesh.n_faces())) {
    const FaceHandle f(i);
    if (!ctx.mesh.status(f).deleted() && ctx.is_active(f) && cannot_follow_domain(ctx, f))
      found.push_back(f);
  }
  std::size_t split = 0, short_edges = 0;
  for (FaceHandle f : found) {
    if (ctx.mesh.status(f).deleted() || !cannot_follow_domain(ctx, f)) continue;
    const EdgeHandle e = edge_across(ctx, f);
    if (!e.is_valid() || !ctx.is_active(e)) continue;
    if (!long_enough(ctx, e)) {
      ++short_edges;
      continue;
    }
    // A half of a split across a rim can still bridge it: the new vertex relaxes without the
    // refusal (which would undo the split), and the next pass splits the halves that still
    // cannot follow D.
    ctx.keep_following = false;
    split += split_at_parent(ctx, e);
    ctx.keep_following = true;
  }
  ctx.dynamic.end(Op::Split);
  if (!found.empty())
    spdlog::debug("{} triangles cannot follow D: {} split, {} with the edge at the floor",
                  found.size(), split, short_edges);
}

}  // namespace dynremesh
