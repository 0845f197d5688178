#include "core/quadric_coarsen.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/dcm.h"
#include "core/geometry.h"
#include "core/remesher.h"
#include "core/uniform_refinement.h"

namespace dynremesh {

namespace {

// A symmetric 4x4 quadric (Garland–Heckbert): the sum of w (n.x + d)^2 over its planes.
struct Quadric {
  std::array<double, 10> q{};  // a00 a01 a02 a03 a11 a12 a13 a22 a23 a33

  void add_plane(const Vec3& n, double d, double w) {
    const double v[4] = {n[0], n[1], n[2], d};
    int k = 0;
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j) q[k++] += w * v[i] * v[j];
  }
  Quadric& operator+=(const Quadric& o) {
    for (int k = 0; k < 10; ++k) q[k] += o.q[k];
    return *this;
  }
  double error(const Vec3& p) const {
    const double x = p[0], y = p[1], z = p[2];
    return q[0] * x * x + 2 * q[1] * x * y + 2 * q[2] * x * z + 2 * q[3] * x + q[4] * y * y +
           2 * q[5] * y * z + 2 * q[6] * y + q[7] * z * z + 2 * q[8] * z + q[9];
  }
};

double error_sum(const Quadric& a, const Quadric& b, const Vec3& p) {
  return a.error(p) + b.error(p);
}

// Face planes (area-weighted) and, along bone and boundary edges, planes through the edge
// perpendicular to each of its faces, which keep creases and the boundary from sliding.
std::vector<Quadric> initial_quadrics(const Remesher& r, double boundary_weight) {
  const Mesh& m = r.mesh();
  std::vector<Quadric> q(m.n_vertices());
  for (auto f : m.faces()) {
    auto h = m.halfedge_handle(f);
    const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h),
                       c = m.to_vertex_handle(m.next_halfedge_handle(h));
    const Vec3 n2 = triangle_normal_unnormalized(m.point(a), m.point(b), m.point(c));
    const double len = n2.norm();
    if (!(len > 0)) continue;
    const Vec3 n = n2 / len;
    const double d = -OpenMesh::dot(n, m.point(a));
    for (auto v : {a, b, c}) q[v.idx()].add_plane(n, d, 0.5 * len);
  }
  for (auto e : m.edges()) {
    if (!m.is_boundary(e) && !r.skeleton().is_bone(e)) continue;
    for (int k = 0; k < 2; ++k) {
      const auto h = m.halfedge_handle(e, k);
      if (m.is_boundary(h)) continue;
      const VertexHandle a = m.from_vertex_handle(h), b = m.to_vertex_handle(h);
      const Vec3 dir = m.point(b) - m.point(a);
      const Vec3 fn = m.calc_face_normal(m.face_handle(h));
      Vec3 n = OpenMesh::cross(dir, fn);
      const double len = n.norm();
      if (!(len > 0)) continue;
      n /= len;
      const double d = -OpenMesh::dot(n, m.point(a));
      const double w = boundary_weight * dir.sqrnorm();
      q[a.idx()].add_plane(n, d, w);
      q[b.idx()].add_plane(n, d, w);
    }
  }
  return q;
}

// 16 bytes: the heap's sift-downs are the coarsening's hottest loop and miss the cache (bunny:
// 200k+ entries), so a candidate carries no more than the key and the staleness stamp.
struct Candidate {
  double cost;
  int halfedge;
  unsigned stamp;  // of the halfedge when pushed
  // Min-heap by cost, ties by halfedge index (deterministic).
  bool operator<(const Candidate& o) const {
    return cost != o.cost ? cost > o.cost : halfedge > o.halfedge;
  }
};

class QuadricQueue {
 public:
  QuadricQueue(Remesher& r, const QuadricCoarsenOptions& o)
      : r_(r),
        m_(r.mesh()),
        o_(o),
        q_(initial_quadrics(r, o.boundary_weight)),
        stamp_(m_.n_halfedges(), 0),
        queued_(m_.n_halfedges(), 0) {}

  // Collapses until `faces` faces remain or no candidate passes; returns the face count.
  std::size_t run(std::size_t faces, double min_angle_deg, QuadricCoarsenReport& report) {
    min_angle_ = min_angle_deg * M_PI / 180.0;
    heap_.clear();
    std::fill(queued_.begin(), queued_.end(), 0);
    for (auto v : m_.vertices()) push_outgoing(v);
    compact_at_ = 2 * heap_.size();
    RemeshContext ctx = r_.context();
    // The collapses read no C(Delta) (it may be paused): no refusal of triangles that cannot
    // follow D (fold_split.h), which reads it. A coarse mesh cannot follow thin parts anyway.
    ctx.keep_following = false;
    while (faces_ > faces && !heap_.empty()) {
      std::pop_heap(heap_.begin(), heap_.end());
      const Candidate c = heap_.back();
      heap_.pop_back();
      if (stale(c)) continue;
      queued_[c.halfedge] = 0;
      const HalfedgeHandle h(c.halfedge);
      const VertexHandle from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
      if (!legal(ctx, h)) continue;
      const std::size_t removed =
          (m_.is_boundary(h) ? 0 : 1) + (m_.is_boundary(m_.opposite_halfedge_handle(h)) ? 0 : 1);
      if (!r_.dynamic().collapse(h)) {
        ++refused_.vetoed;
        continue;
      }
      ++report.collapses;
      faces_ -= removed;
      q_[to.idx()] += q_[from.idx()];
      touch(to);
      if (heap_.size() > compact_at_) compact();
    }
    r_.dynamic().end(Op::Collapse);
    return faces_;
  }

  void set_faces(std::size_t n) { faces_ = n; }
  const QuadricCoarsenReport::Refusals& refusals() const { return refused_; }

 private:
  // Queues h's collapse at its current cost; any earlier candidate of h goes stale.
  void push(HalfedgeHandle h) {
    const VertexHandle from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
    heap_.push_back(
        {error_sum(q_[from.idx()], q_[to.idx()], m_.point(to)), h.idx(), ++stamp_[h.idx()]});
    std::push_heap(heap_.begin(), heap_.end());
    queued_[h.idx()] = 1;
  }
  void push_outgoing(VertexHandle v) {
    for (auto h : m_.voh_range(v)) push(h);
  }

  // A candidate that can never be taken: its edge is gone, or a newer candidate of its halfedge
  // was pushed. That covers a halfedge whose end was removed too: a collapse hands the removed
  // vertex's halfedges to the kept one, and touch() pushes every halfedge at the kept vertex
  // again, so their old candidates carry old stamps. Edges and stamps never come back, so a
  // stale candidate stays stale.
  bool stale(const Candidate& c) const {
    const HalfedgeHandle h(c.halfedge);
    return m_.status(m_.edge_handle(h)).deleted() || stamp_[c.halfedge] != c.stamp;
  }

  // Every collapse pushes a dozen or more candidates and takes one, so the heap fills with stale
  // ones (bunny to 300 faces: 0.71 M pushes), and its pushes and pops miss the cache. Dropping the
  // stale ones changes no pop: the order (cost, halfedge) is strict, and they would be skipped.
  void compact() {
    heap_.erase(
        std::remove_if(heap_.begin(), heap_.end(), [&](const Candidate& c) { return stale(c); }),
        heap_.end());
    std::make_heap(heap_.begin(), heap_.end());
    compact_at_ = std::max<std::size_t>(2 * heap_.size(), 1024);
  }

  // `to` has a new quadric, and it and its neighbours have new rings. A candidate's cost reads
  // the quadrics of its two ends and the position of its target, so only the halfedges out of
  // `to` and into it have new costs: they are queued again. The neighbours' other candidates
  // still in the queue keep their keys bit for bit, so the queue pops exactly what re-queueing
  // all of them would (that pushed ~40 candidates per collapse, 1.5 M for bunny to 300 faces,
  // and the pushes were a third of the coarsening). Candidates popped and refused are queued
  // again: their rings changed.
  void touch(VertexHandle to) {
    push_outgoing(to);
    for (auto h : m_.voh_range(to)) {
      const HalfedgeHandle in = m_.opposite_halfedge_handle(h);
      push(in);
      const VertexHandle n = m_.to_vertex_handle(h);
      for (auto g : m_.voh_range(n))
        if (!queued_[g.idx()]) push(g);
    }
  }

  // DCM's collapse test without its length limit, then the normal turn and angle tests on the
  // triangles around `from` that survive with `to` in its place.
  bool legal(RemeshContext& ctx, HalfedgeHandle h) {
    if (!collapse_allowed(ctx, h, std::numeric_limits<double>::infinity())) {
      ++refused_.dcm;
      return false;
    }
    const VertexHandle from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
    const Vec3& pt = m_.point(to);
    const Vec3& pf = m_.point(from);
    const double cos_turn = std::cos(o_.max_normal_turn * M_PI / 180.0);
    double old_min = std::numeric_limits<double>::max(), new_min = old_min;
    for (auto hh : m_.voh_range(from)) {
      if (m_.is_boundary(hh)) continue;
      const VertexHandle a = m_.to_vertex_handle(hh);
      const VertexHandle b = m_.to_vertex_handle(m_.next_halfedge_handle(hh));
      const Vec3 &pa = m_.point(a), &pb = m_.point(b);
      old_min = std::min(old_min, min_angle(pf, pa, pb));
      if (a == to || b == to) continue;
      const Vec3 before = triangle_normal_unnormalized(pf, pa, pb);
      const Vec3 after = triangle_normal_unnormalized(pt, pa, pb);
      const double d = before.norm() * after.norm();
      if (!(d > 0) || OpenMesh::dot(before, after) < cos_turn * d) {
        ++refused_.normal_turn;
        return false;
      }
      new_min = std::min(new_min, min_angle(pt, pa, pb));
    }
    if (new_min >= std::min(min_angle_, old_min)) return true;
    ++refused_.angle;
    return false;
  }

  Remesher& r_;
  const Mesh& m_;
  const QuadricCoarsenOptions& o_;
  std::vector<Quadric> q_;
  std::vector<unsigned> stamp_;  // per halfedge: its latest candidate's
  std::vector<char> queued_;     // per halfedge: its latest candidate is in the queue
  std::vector<Candidate> heap_;
  std::size_t faces_ = 0;
  std::size_t compact_at_ = 0;
  double min_angle_ = 0;
  QuadricCoarsenReport::Refusals refused_;
};

}  // namespace

QuadricCoarsenReport quadric_coarsen(Remesher& r, const QuadricCoarsenOptions& o) {
  QuadricCoarsenReport report;
  QuadricQueue queue(r, o);
  queue.set_faces(r.num_faces());
  // The angle guard can stop the queue short of the count (every remaining collapse would make
  // a needle): go on with a looser one. Dropping it at once made bunny's needles (2 %: min angle
  // 0.8 degrees after a 20 degree guard stalled).
  for (double guard = o.min_angle;; guard *= 0.5) {
    if (guard < 1.0) guard = 0.0;
    report.faces = queue.run(o.faces, guard, report);
    if (report.faces <= o.faces || guard == 0.0) break;
  }
  report.reached = report.faces <= o.faces;
  report.refusals = queue.refusals();
  spdlog::debug(
      "quadric coarsening: {} collapses, {} faces; refused: {} by DCM's test, {} normal turn, {} "
      "angle, {} by a Hub client",
      report.collapses, report.faces, report.refusals.dcm, report.refusals.normal_turn,
      report.refusals.angle, report.refusals.vetoed);
  return report;
}

namespace {

// The angle between the normals of (a, b, c) and (b, a, d) is at most `limit` (radians).
bool nearly_planar(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, double cos_limit) {
  const Vec3 n1 = triangle_normal_unnormalized(a, b, c);
  const Vec3 n2 = triangle_normal_unnormalized(b, a, d);
  const double len = n1.norm() * n2.norm();
  return len > 0 && OpenMesh::dot(n1, n2) >= cos_limit * len;
}

// Passes of flips that raise the smaller angle of a nearly planar pair (and keep it so), until
// none flips (at most 8).
std::size_t angle_flips(Remesher& r, double max_dihedral_deg) {
  const double cos_limit = std::cos(max_dihedral_deg * M_PI / 180.0);
  RemeshContext ctx = r.context();
  ctx.keep_following = false;  // as in the collapses above: no C(Delta) is read
  Mesh& m = ctx.mesh;
  std::size_t total = 0;
  for (int pass = 0; pass < 8; ++pass) {
    std::size_t flips = 0;
    for (std::size_t i = 0; i < m.n_edges(); ++i) {
      const EdgeHandle e(static_cast<int>(i));
      if (m.status(e).deleted() || m.is_boundary(e) || r.skeleton().is_bone(e)) continue;
      if (!flip_improves_angles(ctx, e) || !m.is_flip_ok(e)) continue;
      const auto h = m.halfedge_handle(e, 0);
      const Vec3& a = m.point(m.from_vertex_handle(h));
      const Vec3& b = m.point(m.to_vertex_handle(h));
      const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
      const Vec3& d =
          m.point(m.to_vertex_handle(m.next_halfedge_handle(m.opposite_halfedge_handle(h))));
      if (!nearly_planar(a, b, c, d, cos_limit) || !nearly_planar(c, d, b, a, cos_limit)) continue;
      if (!flip_keeps_geometry(ctx, e)) continue;
      if (r.dynamic().flip(e)) ++flips;
    }
    total += flips;
    if (flips == 0) break;
  }
  r.dynamic().end(Op::Flip);
  return total;
}

// Vertices of triangles with a smaller angle than `limit` (radians).
std::vector<VertexHandle> sliver_vertices(const Mesh& m, double limit) {
  std::vector<char> mark(m.n_vertices(), 0);
  for (auto f : m.faces())
    if (face_min_angle(m, f) < limit)
      for (auto v : m.fv_range(f)) mark[v.idx()] = 1;
  std::vector<VertexHandle> out;
  for (auto v : m.vertices())
    if (mark[v.idx()]) out.push_back(v);
  return out;
}

}  // namespace

PolishReport polish_angles(Remesher& r, const PolishOptions& o) {
  PolishReport report;
  report.flips = angle_flips(r, o.flip_max_dihedral);
  r.measure_all_coverage(o.threads);
  for (int sweep = 0; sweep < o.relax_sweeps && o.relax_below > 0; ++sweep) {
    const auto vertices = sliver_vertices(r.mesh(), o.relax_below * M_PI / 180.0);
    if (vertices.empty()) break;
    for (auto v : vertices) {
      const LocalParamPtr map = ring_map(r, v);
      if (map && r.relax(v, *map) == RelaxOutcome::Moved) ++report.relaxed;
    }
    r.dynamic().end(Op::Move);
    report.flips += angle_flips(r, o.flip_max_dihedral);
  }
  spdlog::debug("polish: {} flips, {} moves", report.flips, report.relaxed);
  return report;
}

}  // namespace dynremesh
