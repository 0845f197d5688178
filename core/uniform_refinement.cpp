#include "core/uniform_refinement.h"

#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <span>

#include "core/aabb_tree.h"
#include "core/bone_slide.h"
#include "core/errors.h"
#include "core/relaxation_classes.h"

namespace dynremesh {

namespace {

std::optional<Vec2> uv_of(const RingView& ring, VertexHandle n) {
  for (std::size_t i = 0; i < ring.neighbors.size(); ++i)
    if (ring.neighbors[i] == n) return ring.neighbor_uv[i];
  return std::nullopt;
}

// The point at fraction t from a to b along D's bones: the 1D umbrella with weights (1 - t, t),
// which walks the arc length of the polyline from v's place (on a parent) to the weighted mean.
std::optional<LinkPoint> bone_point_between(const Remesher& r, VertexHandle v, VertexHandle a,
                                            VertexHandle b, double t) {
  auto slide =
      bone_slide(r.domain(), r.domain_skeleton(), r.link(v), r.link(a), r.link(b), 1.0 - t, t);
  if (!slide) return std::nullopt;
  const BonePoint bp = point_along(r.domain(), slide->path, slide->distance);
  if (!bp.h.is_valid()) return std::nullopt;
  return link_on_edge(r.domain(), bp.h, bp.t);
}

using Target = std::function<std::optional<Vec2>(const RingView&)>;

// The chooser that moves v a fraction s of the way from where it sits to `target`'s point.
MoveChooser towards(const Remesher& r, const Target& target, double s) {
  return [&r, &target, s](const RingView& ring) -> std::optional<LinkPoint> {
    auto q = target(ring);
    if (!q) return std::nullopt;
    return ring.param.locate(r.domain(), ring.p + (*q - ring.p) * s);
  };
}

// The first half of a placement, which only reads (so placements far enough apart are worked out
// concurrently, relaxation_classes.h): v's ring map and the move to the subdivision point in it.
struct PlacementStart {
  LocalParamPtr map;
  bool borrowed = false;  // a split corner's kept map, not one built for v
  PlannedMove full;
};

PlacementStart start_placement(Remesher& r, VertexHandle v, const Target& target,
                               std::span<const LocalParamPtr> donors) {
  PlacementStart start;
  // A donor that does not hold v's ring gives a Skipped plan (the ring does not map: the test
  // holds_ring makes), so the plan itself is the test, and a held ring is mapped once.
  for (const LocalParamPtr& map : donors) {
    if (!map) continue;
    PlannedMove plan = r.plan_move(v, towards(r, target, 1.0), *map);
    if (plan.kind == PlannedMove::Kind::Skipped) continue;
    start.map = map;
    start.borrowed = true;
    start.full = std::move(plan);
    return start;
  }
  start.map = ring_map(r, v);
  if (start.map) start.full = r.plan_move(v, towards(r, target, 1.0), *start.map);
  return start;
}

// Places v at the point `target` picks in a map of its 1-ring (ring_map): the subdivision point
// first, then halfway back towards where v sits, as a relaxation move is halved while it folds.
// Relaxation after the level moves whatever is left short of its point.
bool finish_placement(Remesher& r, VertexHandle v, const Target& target, PlacementStart& start) {
  if (!start.map) {
    // No disk around the ring (a thin part of D): the cached map, grown from C(Delta), may be one.
    r.move(v, towards(r, target, 1.0));
    return false;
  }
  const LocalParam& map = *start.map;
  for (double s = 1.0; s > 0.2; s *= 0.5) {
    const RelaxOutcome outcome =
        s == 1.0 ? r.make_move(start.full) : r.move(v, towards(r, target, s), map);
    if (outcome == RelaxOutcome::Moved) return s == 1.0;
    if (outcome == RelaxOutcome::Skipped) return false;
  }
  // Still on its parent, v would leave two degenerate triangles: take the subdivision point with
  // the mean-normal fold test, which noisy D normals under a coarse triangle do not block.
  std::optional<LinkPoint> wanted;
  const MoveChooser full = towards(r, target, 1.0);
  const RelaxOutcome outcome = r.move(
      v,
      [&](const RingView& ring) {
        wanted = full(ring);
        return wanted;
      },
      map, /*strict_fold_test=*/false);
  if (outcome == RelaxOutcome::Moved) return true;
  // Last resort: a degenerate triangle in a level is worse than a triangle that leans against
  // D (it breaks every later map and is dropped by loaders), so the point is taken unchecked,
  // still through Dynamic so every client follows.
  if (wanted) r.dynamic().move(v, *wanted, lift(r.domain(), *wanted), &map);
  return false;
}

// The subdivision point of the vertex just split off edge a-b, at fraction t of a -> b: in the
// plane of v's ring map, or along D's bones for a bone vertex (nullopt: no bone point found).
std::optional<Target> edge_target(const Remesher& r, VertexHandle v, VertexHandle a, VertexHandle b,
                                  double t) {
  if (r.skeleton().role(v) == SkeletonRole::Bone) {
    auto lp = bone_point_between(r, v, a, b, t);
    if (!lp) return std::nullopt;
    return Target([&r, at = *lp](const RingView& ring) { return ring.param.map(r.domain(), at); });
  }
  return Target([a, b, t](const RingView& ring) -> std::optional<Vec2> {
    auto ua = uv_of(ring, a), ub = uv_of(ring, b);
    if (!ua || !ub) return std::nullopt;
    return *ua + (*ub - *ua) * t;
  });
}

// A face centre: the centroid of its three neighbours in the plane.
std::optional<Vec2> centroid_target(const RingView& ring) {
  if (ring.neighbors.empty()) return std::nullopt;
  Vec2 sum(0, 0);
  for (const Vec2& uv : ring.neighbor_uv) sum += uv;
  return sum / double(ring.neighbor_uv.size());
}

// The link point of point p on D face f.
LinkPoint barycentric_link(const Domain& d, int f, const Vec3& p) {
  const auto& c = d.corners(f);
  const Vec3 a = d.point(c[0]), b = d.point(c[1]), q = d.point(c[2]);
  const Vec3 v0 = b - a, v1 = q - a, v2 = p - a;
  const double d00 = OpenMesh::dot(v0, v0), d01 = OpenMesh::dot(v0, v1),
               d11 = OpenMesh::dot(v1, v1), d20 = OpenMesh::dot(v2, v0),
               d21 = OpenMesh::dot(v2, v1);
  const double den = d00 * d11 - d01 * d01;
  LinkPoint lp;
  lp.face = f;
  if (!(std::abs(den) > 0)) return lp;  // degenerate D face: its first corner
  const double y = (d11 * d20 - d01 * d21) / den, z = (d00 * d21 - d01 * d20) / den;
  lp.bary = Vec3(1 - y - z, y, z);
  return normalized(lp);
}

std::vector<EdgeHandle> live_edges(const Mesh& m) {
  std::vector<EdgeHandle> out;
  for (auto e : m.edges()) out.push_back(e);
  return out;
}

std::vector<FaceHandle> live_faces(const Mesh& m) {
  std::vector<FaceHandle> out;
  for (auto f : m.faces()) out.push_back(f);
  return out;
}

// A split whose new vertex awaits its placement.
struct Pending {
  VertexHandle v;         // invalid: Dynamic refused the split
  VertexHandle parent;    // where v sits until placed
  std::size_t index = 0;  // v's position in Refinement::added
  std::optional<Target> target;
  Vec3 fallback;  // the subdivision point in space (the projection's aim when unplaced)
  PlacementStart start;
};

class Refiner {
 public:
  Refiner(Remesher& r, int threads, std::span<const LocalParamPtr> kept)
      : r_(r), m_(r.dynamic().mesh()), threads_(threads), kept_(kept) {}

  // Splits the edge from a to b with the new vertex at a, to go at fraction t.
  Pending split_edge(VertexHandle a, VertexHandle b, double t) {
    Pending p;
    const auto h = m_.find_halfedge(a, b);
    if (!h.is_valid() || !r_.dynamic().split(m_.edge_handle(h), a)) {
      ++out_.refused;
      return p;
    }
    p.v = r_.dynamic().data().new_vertex;
    p.parent = a;
    p.index = record(p.v, {a.idx(), b.idx(), -1});
    p.target = edge_target(r_, p.v, a, b, t);
    p.fallback = m_.point(a) + (m_.point(b) - m_.point(a)) * t;
    return p;
  }

  // Splits f 1-to-3 with the new vertex at its first corner, to go at the centroid.
  Pending split_face(FaceHandle f) {
    Pending p;
    std::array<int, 3> corners{};
    int k = 0;
    for (auto v : m_.fv_range(f)) corners[k++] = v.idx();
    const VertexHandle a(corners[0]);
    if (!r_.dynamic().face_split(f, r_.link(a), m_.point(a))) {
      ++out_.refused;
      return p;
    }
    p.v = r_.dynamic().data().new_vertex;
    p.parent = a;
    p.index = record(p.v, corners);
    p.target = Target(centroid_target);
    p.fallback = Vec3(0, 0, 0);
    for (int c : corners) p.fallback += m_.point(VertexHandle(c)) / 3.0;
    return p;
  }

  // The read-only half of a placement (concurrent for splits of one class).
  void start(Pending& p) {
    if (!p.v.is_valid() || !p.target) return;
    // The maps of the split element's corners, which hold its old faces and so v's ring.
    std::array<LocalParamPtr, 3> donors;
    std::size_t n = 0;
    for (int c : out_.parents[p.index])
      if (c >= 0 && static_cast<std::size_t>(c) < kept_.size()) donors[n++] = kept_[c];
    p.start = start_placement(r_, p.v, *p.target, {donors.data(), n});
  }

  void finish(Pending& p) {
    if (!p.v.is_valid()) return;
    out_.maps[p.index] = p.start.map;
    out_.borrowed[p.index] = p.start.borrowed;
    if (p.target && finish_placement(r_, p.v, *p.target, p.start)) return;
    ++out_.unplaced;
    // Still on its parent: the nearest point of D, which beats zero-area faces.
    if (m_.point(p.v) == m_.point(p.parent)) project(p.v, p.fallback);
  }

  // One split placed at once (the triadic edges, whose second split needs the first's place).
  VertexHandle split(VertexHandle a, VertexHandle b, double t) {
    Pending p = split_edge(a, b, t);
    start(p);
    finish(p);
    return p.v;
  }

  // Splits many edges (or faces) in classes whose placements do not interact
  // (relaxation_classes.h): a placement reads the ring of its vertex and the C(Delta) around
  // that ring's vertices, all within the old faces touching the split element's corners (an
  // edge's: its ends and the two opposite corners), and writes only the split element's own
  // old faces. Elements with disjoint corner sets thus neither read what another writes, and a
  // class is split, then placed on several threads, then its moves made in order.
  template <typename Element, typename Corners, typename SplitOne>
  void split_in_classes(const std::vector<Element>& elements, Corners corners, SplitOne split_one) {
    const auto classes = disjoint_classes(
        elements.size(), m_.n_vertices(),
        [&](std::size_t i, std::vector<VertexHandle>& out) { corners(elements[i], out); });
    std::vector<Pending> pending;
    for (const auto& members : classes) {
      pending.clear();
      for (std::size_t i : members) pending.push_back(split_one(elements[i]));
      for_each_concurrently(pending.size(), threads_, [&](std::size_t k) { start(pending[k]); });
      for (auto& p : pending) finish(p);
    }
  }

  void flip(EdgeHandle e) {
    if (r_.dynamic().flip(e))
      ++out_.flips;
    else
      ++out_.refused;
  }

  void flip(VertexHandle a, VertexHandle b) {
    const auto h = m_.find_halfedge(a, b);
    if (h.is_valid())
      flip(m_.edge_handle(h));
    else
      ++out_.refused;
  }

  // The very last resort for a vertex still on its parent (no local map of any kind): the point
  // of D closest to its subdivision point in space. It may land on another sheet of a thin part,
  // but a vertex on its parent leaves zero-area triangles, which break every later level.
  void project(VertexHandle v, const Vec3& target) {
    if (r_.skeleton().role(v) != SkeletonRole::Free) return;  // bones must stay on D's bones
    const AabbTree::Hit hit = r_.closest_on_domain(target);
    if (!hit.face.is_valid()) return;
    const LinkPoint lp = barycentric_link(r_.domain(), hit.face.idx(), hit.point);
    r_.dynamic().move(v, lp, lift(r_.domain(), lp), nullptr);
  }

  void split_faces(const std::vector<FaceHandle>& faces) {
    split_in_classes(
        faces, [&](FaceHandle f, std::vector<VertexHandle>& out) { face_corners(f, out); },
        [&](FaceHandle f) { return split_face(f); });
  }

  void dyadic();
  void sqrt3();
  void triadic();
  Refinement take() { return std::move(out_); }

 private:
  // Returns v's position in out_.added.
  std::size_t record(VertexHandle v, std::array<int, 3> parents) {
    out_.added.push_back(v);
    out_.parents.push_back(parents);
    out_.maps.emplace_back();
    out_.borrowed.push_back(false);
    return out_.added.size() - 1;
  }

  // The corners of the faces on either side of edge e.
  void edge_corners(EdgeHandle e, std::vector<VertexHandle>& out) const {
    for (int side = 0; side < 2; ++side) {
      const auto h = m_.halfedge_handle(e, side);
      out.push_back(m_.to_vertex_handle(h));
      if (!m_.is_boundary(h)) out.push_back(m_.to_vertex_handle(m_.next_halfedge_handle(h)));
    }
  }
  void face_corners(FaceHandle f, std::vector<VertexHandle>& out) const {
    for (auto v : m_.fv_range(f)) out.push_back(v);
  }

  Remesher& r_;
  Mesh& m_;
  int threads_;
  Refinement out_;
  std::span<const LocalParamPtr> kept_;
};

void Refiner::dyadic() {
  const int old_vertices = static_cast<int>(m_.n_vertices());
  split_in_classes(
      live_edges(m_), [&](EdgeHandle e, std::vector<VertexHandle>& out) { edge_corners(e, out); },
      [&](EdgeHandle e) {
        const auto h = m_.halfedge_handle(e, 0);
        return split_edge(m_.from_vertex_handle(h), m_.to_vertex_handle(h), 0.5);
      });
  r_.dynamic().end(Op::Split);
  // In every old face the first split vertex is joined to the opposite old corner (later splits
  // of that face join the first split vertex): the one edge from a new vertex to an old vertex
  // that is not one of its parents. Flipping it completes the 1-to-4 pattern.
  std::vector<std::pair<VertexHandle, VertexHandle>> to_flip;
  for (std::size_t i = 0; i < out_.added.size(); ++i) {
    const VertexHandle v = out_.added[i];
    for (auto n : m_.vv_range(v))
      if (n.idx() < old_vertices && n.idx() != out_.parents[i][0] && n.idx() != out_.parents[i][1])
        to_flip.emplace_back(v, n);
  }
  for (const auto& [a, b] : to_flip) flip(a, b);
  r_.dynamic().end(Op::Flip);
}

void Refiner::sqrt3() {
  const auto edges = live_edges(m_);
  split_faces(live_faces(m_));
  r_.dynamic().end(Op::FaceSplit);
  for (auto e : edges)
    if (!m_.is_boundary(e)) flip(e);
  r_.dynamic().end(Op::Flip);
}

void Refiner::triadic() {
  const auto edges = live_edges(m_);
  split_faces(live_faces(m_));
  r_.dynamic().end(Op::FaceSplit);
  for (auto e : edges) {
    const auto h = m_.halfedge_handle(e, 0);
    const VertexHandle a = m_.from_vertex_handle(h), b = m_.to_vertex_handle(h);
    const VertexHandle first = split(a, b, 1.0 / 3.0);
    if (!first.is_valid()) continue;
    // The second point halves what is left of the edge: 2/3 of a -> b, recorded as 1/3 of b -> a.
    const VertexHandle second = split(b, first, 0.5);
    if (second.is_valid()) out_.parents.back() = {b.idx(), a.idx(), -1};
  }
  r_.dynamic().end(Op::Split);
  // Each face is now a fan of nine triangles around its centre; flipping the centre's edges to
  // the three old corners cuts off the corner triangles and leaves the hexagon around the centre.
  std::vector<std::pair<VertexHandle, VertexHandle>> to_flip;
  for (std::size_t i = 0; i < out_.added.size(); ++i) {
    if (out_.parents[i][2] < 0) continue;
    for (int k = 0; k < 3; ++k)
      to_flip.emplace_back(out_.added[i], VertexHandle(out_.parents[i][k]));
  }
  for (const auto& [a, b] : to_flip) flip(a, b);
  r_.dynamic().end(Op::Flip);
}

}  // namespace

bool holds_ring(const Remesher& r, const LocalParam& map, VertexHandle v) {
  if (!map.map(r.domain(), r.link(v))) return false;
  for (auto n : r.mesh().vv_range(v))
    if (!map.map(r.domain(), r.link(n))) return false;
  return true;
}

LocalParamPtr ring_map(const Remesher& r, VertexHandle v) {
  const Mesh& m = r.mesh();
  std::vector<LinkPoint> points{r.link(v)};
  Vec3 center = m.point(v);
  for (auto n : m.vv_range(v)) {
    points.push_back(r.link(n));
    center += m.point(n);
  }
  center /= double(points.size());
  const FaceList start = faces_containing(r.domain(), r.link(v));
  LocalParamOptions options = r.params().local_param;
  options.circle_on_first_fold = true;  // a circle boundary is always one-to-one
  return build_local_param(r.domain(), center, {start.data(), start.size()}, {}, points, options)
      .param;
}

int face_factor(RefinementKind kind) {
  switch (kind) {
    case RefinementKind::Dyadic:
      return 4;
    case RefinementKind::Sqrt3:
      return 3;
    case RefinementKind::Triadic:
      return 9;
  }
  return 1;
}

namespace {
// Room for the refined mesh in every property at once (C(Delta) sets, links, the Hub clients'
// per-element data): grown by doubling while the splits add elements, each array was copied
// about twice, and the copies and their first page touches were about a fifth of the samples of
// bunny's level-4 refinement (the one reservation's page touches remain). Counts of the
// refinement of a triangle mesh with V, E, F elements (deleted ones included: an upper bound).
void reserve_refined(Mesh& m, RefinementKind kind) {
  const std::size_t v = m.n_vertices(), e = m.n_edges(), f = m.n_faces();
  switch (kind) {
    case RefinementKind::Dyadic:  // a vertex per edge; edges halved and three inside each face
      m.reserve(v + e, 2 * e + 3 * f, 4 * f);
      break;
    case RefinementKind::Sqrt3:  // a vertex per face and three edges to it
      m.reserve(v + f, e + 3 * f, 3 * f);
      break;
    case RefinementKind::Triadic:  // two vertices per edge, one per face; nine faces per face
      m.reserve(v + 2 * e + f, 3 * e + 9 * f, 9 * f);
      break;
  }
}
}  // namespace

Refinement refine_uniformly(Remesher& r, RefinementKind kind, int threads,
                            std::span<const LocalParamPtr> kept_maps) {
  if (kind == RefinementKind::Sqrt3 && r.skeleton().num_bone_edges() > 0)
    throw InputError(
        "a single sqrt3 step would flip bone edges (features or the boundary); apply two steps "
        "at once (the triadic split)");
  reserve_refined(r.dynamic().mesh(), kind);
  Refiner refiner(r, threads, kept_maps);
  switch (kind) {
    case RefinementKind::Dyadic:
      refiner.dyadic();
      break;
    case RefinementKind::Sqrt3:
      refiner.sqrt3();
      break;
    case RefinementKind::Triadic:
      refiner.triadic();
      break;
  }
  return refiner.take();
}

}  // namespace dynremesh
