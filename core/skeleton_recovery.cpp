#include "core/skeleton_recovery.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <limits>
#include <optional>
#include <vector>

#include "core/dcm.h"
#include "core/geometry.h"
#include "core/relaxation.h"
#include "core/skeleton.h"

namespace dynremesh {

namespace {

// Rounds of placing and flipping: a second round catches vertices whose ring a flip of the first
// changed.
constexpr int kRecoveryRounds = 2;
// A vertex whose bone point lies closer than this fraction of the edge to a placed neighbour's is
// across the bone from it.
constexpr double kCrowded = 0.5;

// Distance from p to the segment a-b, and the parameter of the nearest point.
std::pair<double, double> segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  const double t = len2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return {(a + ab * t - p).norm(), t};
}

LinkPoint link_at_vertex(const Domain& d, int v) {
  LinkPoint lp;
  lp.face = d.vertex_faces(v).front();
  lp.bary = Vec3(0, 0, 0);
  const auto& c = d.corners(lp.face);
  for (int k = 0; k < 3; ++k)
    if (c[k] == v) lp.bary[k] = 1.0;
  return lp;
}

bool is_free(const RemeshContext& ctx, const Skeleton& s, VertexHandle v) {
  return !ctx.mesh.status(v).deleted() && !ctx.mesh.is_isolated(v) && !ctx.mesh.is_boundary(v) &&
         s.role(v) == SkeletonRole::Free;
}

// M faces over each D face (from C(Delta)).
std::vector<std::vector<FaceHandle>> faces_over_domain(const RemeshContext& ctx) {
  std::vector<std::vector<FaceHandle>> over(ctx.domain.num_faces());
  for (auto f : ctx.mesh.faces())
    for (int g : ctx.coverage.coverage(f).faces) over[g].push_back(f);
  return over;
}

// The distance from p to the 3D triangle of M face f (to its plane when p projects inside it,
// else to its nearest edge).
double distance_to_face(const Mesh& m, FaceHandle f, const Vec3& p) {
  const std::array<Vec3, 3> t = face_corners(m, f);
  double best = std::numeric_limits<double>::max();
  for (int i = 0; i < 3; ++i)
    best = std::min(best, segment_distance(p, t[i], t[(i + 1) % 3]).first);
  const Vec3 n = triangle_normal_unnormalized(t[0], t[1], t[2]);
  const double len = n.norm();
  if (!(len > 0)) return best;
  bool inside = true;
  for (int i = 0; i < 3; ++i)
    inside &= OpenMesh::dot(OpenMesh::cross(t[(i + 1) % 3] - t[i], p - t[i]), n) >= 0;
  return inside ? std::abs(OpenMesh::dot(p - t[0], n)) / len : best;
}

// No free vertex could move onto corner c (e.g. the M triangle over it has chain ends of three
// creases for corners, all on the skeleton): split the nearest M triangle over c at c, when its
// three children face like D.
bool split_at_corner(RemeshContext& ctx, int c, const std::vector<std::vector<FaceHandle>>& over) {
  const Vec3& p = ctx.domain.point(c);
  FaceHandle best;
  double nearest = std::numeric_limits<double>::max();
  for (int g : ctx.domain.vertex_faces(c))
    for (auto f : over[g])
      if (!ctx.mesh.status(f).deleted())
        if (const double dist = distance_to_face(ctx.mesh, f, p); dist < nearest)
          nearest = dist, best = f;
  if (!best.is_valid()) return false;
  const LinkPoint target = link_at_vertex(ctx.domain, c);
  std::array<VertexHandle, 3> v;
  int k = 0;
  for (auto w : ctx.mesh.fv_range(best)) v[k++] = w;
  for (int i = 0; i < 3; ++i) {
    const VertexHandle a = v[i], b = v[(i + 1) % 3];
    if (!faces_like_domain(ctx.domain, ctx.mesh.point(a), ctx.mesh.point(b), p, ctx.link_of(a),
                           ctx.link_of(b), target))
      return false;
  }
  return ctx.dynamic.face_split(best, target, p);
}

std::size_t place_corners(RemeshContext& ctx, Skeleton& s) {
  const Domain& d = ctx.domain;
  const DomainSkeleton& ds = s.domain_skeleton();
  std::vector<char> occupied(d.mesh().n_vertices(), 0);
  for (auto v : ctx.mesh.vertices())
    if (!ctx.mesh.status(v).deleted())
      if (int dv = domain_vertex_of(d, ctx.link_of(v)); dv >= 0) occupied[dv] = 1;
  const auto over = faces_over_domain(ctx);
  std::size_t placed = 0;
  for (int c = 0; c < static_cast<int>(d.mesh().n_vertices()); ++c) {
    if (occupied[c] || !ds.is_corner(c) || d.vertex_faces(c).empty()) continue;
    // Candidates: the free corners of the M triangles over c's faces, nearest first.
    std::vector<std::pair<double, VertexHandle>> candidates;
    for (int g : d.vertex_faces(c))
      for (auto f : over[g])
        for (auto v : ctx.mesh.fv_range(f))
          if (is_free(ctx, s, v))
            candidates.emplace_back((ctx.mesh.point(v) - d.point(c)).norm(), v);
    std::sort(candidates.begin(), candidates.end());
    candidates.erase(std::unique(candidates.begin(), candidates.end()), candidates.end());
    const LinkPoint target = link_at_vertex(d, c);
    bool done = false;
    for (std::size_t i = 0; i < candidates.size() && i < 4 && !done; ++i)
      done = move_vertex(ctx, candidates[i].second, [&](const RingView&) {
               return std::optional(target);
             }) == RelaxOutcome::Moved;
    if (!done) done = split_at_corner(ctx, c, over);
    if (!done)
      spdlog::debug("skeleton recovery: corner {} at ({}, {}, {}) left without a vertex", c,
                    d.point(c)[0], d.point(c)[1], d.point(c)[2]);
    placed += done;
  }
  ctx.dynamic.end(Op::FaceSplit);
  return placed;
}

struct BoneTarget {
  double distance = std::numeric_limits<double>::max();
  LinkPoint link;
  Vec3 point;
};

// The nearest point of D's bones under v's 1-ring (the bone edges of the D faces its faces cover).
std::optional<BoneTarget> nearest_bone_point(const RemeshContext& ctx, const DomainSkeleton& ds,
                                             VertexHandle v) {
  const Domain& d = ctx.domain;
  const Mesh& dm = d.mesh();
  boost::container::small_vector<int, 48> faces;
  ctx.coverage.ring_faces(v, faces);
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  std::optional<BoneTarget> best;
  const Vec3& p = ctx.mesh.point(v);
  for (int g : faces)
    for (auto h : dm.fh_range(FaceHandle(g))) {
      if (!ds.is_bone(h)) continue;
      const Vec3& a = d.point(dm.from_vertex_handle(h).idx());
      const Vec3& b = d.point(dm.to_vertex_handle(h).idx());
      const auto [dist, t] = segment_distance(p, a, b);
      if (!best || dist < best->distance)
        best = BoneTarget{dist, link_on_edge(d, h, t), a + (b - a) * t};
    }
  return best;
}

double mean_ring_edge(const Mesh& m, VertexHandle v) {
  double sum = 0;
  int n = 0;
  for (auto w : m.vv_range(v)) sum += (m.point(w) - m.point(v)).norm(), ++n;
  return n ? sum / n : 0.0;
}

// True when the bone point lies along a bone edge M has already, opposite v in one of v's faces:
// the bone is followed there, and v is just its neighbour.
bool followed_already(const RemeshContext& ctx, const Skeleton& s, VertexHandle v,
                      const Vec3& point) {
  const Mesh& m = ctx.mesh;
  for (auto h : m.voh_range(v)) {
    if (m.is_boundary(h)) continue;
    const auto opposite = m.next_halfedge_handle(h);
    if (!s.is_bone(m.edge_handle(opposite))) continue;
    const Vec3& a = m.point(m.from_vertex_handle(opposite));
    const Vec3& b = m.point(m.to_vertex_handle(opposite));
    if (segment_distance(point, a, b).first < 0.25 * (b - a).norm()) return true;
  }
  return false;
}

std::size_t place_bone_vertices(RemeshContext& ctx, Skeleton& s) {
  const DomainSkeleton& ds = s.domain_skeleton();
  struct Candidate {
    double distance;
    VertexHandle v;
    BoneTarget target;
  };
  std::vector<Candidate> candidates;
  int far = 0, followed = 0, crowded_out = 0, refused = 0;  // for the debug log
  for (auto v : ctx.mesh.vertices()) {
    if (!is_free(ctx, s, v)) continue;
    const auto t = nearest_bone_point(ctx, ds, v);
    if (!t || !(t->distance > 0)) continue;
    if (t->distance >= 0.6 * mean_ring_edge(ctx.mesh, v)) {
      spdlog::trace("recovery far at ({}, {}, {})", t->point[0], t->point[1], t->point[2]);
      ++far;
      continue;
    }
    if (followed_already(ctx, s, v, t->point)) {
      ++followed;
      continue;
    }
    candidates.push_back({t->distance, v, *t});
  }
  // Nearest first; ties by handle, so the result does not depend on the sort's stability.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.distance != b.distance ? a.distance < b.distance : a.v.idx() < b.v.idx();
  });
  std::vector<char> moved(ctx.mesh.n_vertices(), 0);
  std::vector<Vec3> bone_point(ctx.mesh.n_vertices());
  std::size_t placed = 0;
  for (const auto& c : candidates) {
    // The vertex across the bone from one already placed would land next to it: it stays.
    bool crowded = false;
    for (auto n : ctx.mesh.vv_range(c.v)) {
      const bool placed_n = moved[n.idx()] || s.role(n) != SkeletonRole::Free;
      const Vec3& at = moved[n.idx()] ? bone_point[n.idx()] : ctx.mesh.point(n);
      if (placed_n && (at - c.target.point).norm() <
                          kCrowded * (ctx.mesh.point(n) - ctx.mesh.point(c.v)).norm())
        crowded = true;
    }
    if (crowded) {
      spdlog::trace("recovery crowded at ({}, {}, {})", c.target.point[0], c.target.point[1],
                    c.target.point[2]);
      ++crowded_out;
      continue;
    }
    const auto outcome =
        move_vertex(ctx, c.v, [&](const RingView&) { return std::optional(c.target.link); });
    if (outcome != RelaxOutcome::Moved) {
      spdlog::trace("recovery refused at ({}, {}, {})", c.target.point[0], c.target.point[1],
                    c.target.point[2]);
      ++refused;  // kernel or fold test (e.g. it would flatten a triangle along the bone)
      continue;
    }
    moved[c.v.idx()] = 1;
    bone_point[c.v.idx()] = c.target.point;
    ++placed;
  }
  spdlog::debug(
      "skeleton recovery: {} candidates, {} placed, {} far, {} followed, {} crowded, {} refused",
      candidates.size(), placed, far, followed, crowded_out, refused);
  return placed;
}

// True when M vertices a and b lie on one bone line of D, at most 1.5 times their distance apart
// along it.
bool joined_along_bones(const RemeshContext& ctx, const DomainSkeleton& ds, VertexHandle a,
                        VertexHandle b) {
  const Domain& d = ctx.domain;
  const auto pa = bone_point_of(d, ds, ctx.link_of(a));
  const auto pb = bone_point_of(d, ds, ctx.link_of(b));
  if (!pa || !pb || !pa->h.is_valid()) return false;
  const Vec3 target = ctx.mesh.point(b);
  const double limit = 1.5 * (target - ctx.mesh.point(a)).norm();
  const double tolerance = 1e-9 * d.bbox_diagonal();
  const Mesh& dm = d.mesh();
  for (auto first : walk_directions(d, ds, *pa)) {
    bool found = false;
    walk_bones(d, ds, *pa, first, [&](const BoneSegment& seg) {
      if (seg.arc_start > limit) return true;  // too far: stop, not found
      const Vec3& from = d.point(dm.from_vertex_handle(seg.h).idx());
      const Vec3& to = d.point(dm.to_vertex_handle(seg.h).idx());
      const Vec3 s0 = from + (to - from) * seg.t0, s1 = from + (to - from) * seg.t1;
      found = segment_distance(target, s0, s1).first <= tolerance;
      return found;
    });
    if (found) return true;
  }
  return false;
}

std::size_t align_to_bones(RemeshContext& ctx, const Skeleton& s) {
  Mesh& m = ctx.mesh;
  std::size_t flips = 0;
  for (auto e : m.edges()) {
    if (m.status(e).deleted() || m.is_boundary(e) || s.is_bone(e)) continue;
    const auto h = m.halfedge_handle(e, 0);
    const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
    const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h));
    const VertexHandle dd =
        m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(h)));
    if (s.role(a) != SkeletonRole::Free || s.role(b) != SkeletonRole::Free) continue;
    if (m.find_halfedge(c, dd).is_valid()) continue;
    if (!joined_along_bones(ctx, s.domain_skeleton(), c, dd)) continue;
    if (!m.is_flip_ok(e) || !flip_keeps_geometry(ctx, e)) continue;
    if (ctx.dynamic.flip(e)) ++flips;
  }
  ctx.dynamic.end(Op::Flip);
  return flips;
}

}  // namespace

RecoveryReport recover_skeleton(RemeshContext& ctx, Skeleton& skeleton) {
  RecoveryReport report;
  report.corners_placed = place_corners(ctx, skeleton);
  skeleton.classify_from_link();
  // A second round places the vertices the first left out next to a placed neighbour, once the
  // flips have joined the placed ones into bone chains.
  for (int round = 0; round < kRecoveryRounds; ++round) {
    const std::size_t placed = place_bone_vertices(ctx, skeleton);
    ctx.dynamic.end(Op::Move);
    skeleton.classify_from_link();
    const std::size_t flips = align_to_bones(ctx, skeleton);
    if (flips) skeleton.classify_from_link();
    report.bone_vertices_placed += placed;
    report.alignment_flips += flips;
    if (placed + flips == 0) break;
  }
  return report;
}

}  // namespace dynremesh
