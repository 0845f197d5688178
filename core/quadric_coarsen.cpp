#include "core/quadric_coarsen.h"

#include <spdlog/spdlog.h>

#include <OpenMesh/Tools/Utils/HeapT.hh>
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

// The queue's order: by cost, ties by halfedge index (deterministic, and strict: no two
// candidates tie).
struct Key {
  double cost = 0;
  int halfedge = -1;  // -1: the vertex has no queued halfedge (it is not in the heap)
  bool operator<(const Key& o) const {
    return cost != o.cost ? cost < o.cost : halfedge < o.halfedge;
  }
};

// OpenMesh's indexed heap (Tools/Utils/HeapT.hh, as its Decimater uses it) holds vertices keyed
// by their best queued outgoing halfedge, the interface below giving it the keys and positions.
struct VertexHeapInterface {
  std::vector<Key>* key;
  std::vector<int>* position;
  bool less(VertexHandle a, VertexHandle b) { return (*key)[a.idx()] < (*key)[b.idx()]; }
  bool greater(VertexHandle a, VertexHandle b) { return (*key)[b.idx()] < (*key)[a.idx()]; }
  int get_heap_position(VertexHandle v) { return (*position)[v.idx()]; }
  void set_heap_position(VertexHandle v, int i) { (*position)[v.idx()] = i; }
};

class QuadricQueue {
 public:
  QuadricQueue(Remesher& r, const QuadricCoarsenOptions& o)
      : r_(r),
        m_(r.mesh()),
        o_(o),
        q_(initial_quadrics(r, o.boundary_weight)),
        cost_(m_.n_halfedges(), 0.0),
        queued_(m_.n_halfedges(), 0),
        key_(m_.n_vertices()),
        position_(m_.n_vertices(), -1),
        heap_(VertexHeapInterface{&key_, &position_}) {}

  // Collapses until `faces` faces remain or no candidate passes; returns the face count.
  std::size_t run(std::size_t faces, double min_angle_deg, QuadricCoarsenReport& report) {
    min_angle_ = min_angle_deg * M_PI / 180.0;
    heap_.clear();
    std::fill(position_.begin(), position_.end(), -1);
    for (auto h : m_.halfedges()) queue(h);
    for (auto v : m_.vertices()) refresh(v);
    RemeshContext ctx = r_.context();
    // The collapses read no C(Delta) (it may be paused): no refusal of triangles that cannot
    // follow D (fold_split.h), which reads it. A coarse mesh cannot follow thin parts anyway.
    ctx.keep_following = false;
    while (faces_ > faces && !heap_.empty()) {
      const VertexHandle from = heap_.front();
      const HalfedgeHandle h(key_[from.idx()].halfedge);
      queued_[h.idx()] = 0;
      refresh(from);
      const VertexHandle to = m_.to_vertex_handle(h);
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
      if (heap_.is_stored(from)) heap_.remove(from);
      touch(to);
    }
    r_.dynamic().end(Op::Collapse);
    return faces_;
  }

  void set_faces(std::size_t n) { faces_ = n; }
  const QuadricCoarsenReport::Refusals& refusals() const { return refused_; }

 private:
  // Queues h's collapse at its current cost.
  void queue(HalfedgeHandle h) {
    const VertexHandle from = m_.from_vertex_handle(h), to = m_.to_vertex_handle(h);
    cost_[h.idx()] = error_sum(q_[from.idx()], q_[to.idx()], m_.point(to));
    queued_[h.idx()] = 1;
  }

  // v's key from its queued halfedges, and its place in the heap. Only halfedges of live edges
  // circulate, so the edges a collapse removed drop out here: the queue pops exactly the least
  // (cost, halfedge) of all queued halfedges of live edges, one heap entry per vertex (bunny:
  // 35k entries instead of 200k+ candidates, stale ones among them, whose sift-downs missed the
  // cache and were most of the coarsening's own time).
  void refresh(VertexHandle v) {
    Key best{std::numeric_limits<double>::infinity(), -1};
    for (auto h : m_.voh_range(v)) {
      const Key k{cost_[h.idx()], h.idx()};
      if (queued_[h.idx()] && (best.halfedge < 0 || k < best)) best = k;
    }
    key_[v.idx()] = best;
    if (best.halfedge < 0) {
      if (heap_.is_stored(v)) heap_.remove(v);
    } else if (heap_.is_stored(v)) {
      heap_.update(v);
    } else {
      heap_.insert(v);
    }
  }

  // `to` has a new quadric, and it and its neighbours have new rings. A halfedge's cost reads
  // the quadrics of its two ends and the position of its target, so only the halfedges out of
  // `to` and into it have new costs: they are queued again. The neighbours' other queued
  // halfedges keep their costs bit for bit. Halfedges popped and refused are queued again:
  // their rings changed.
  void touch(VertexHandle to) {
    for (auto h : m_.voh_range(to)) {
      queue(h);
      queue(m_.opposite_halfedge_handle(h));
      for (auto g : m_.voh_range(m_.to_vertex_handle(h)))
        if (!queued_[g.idx()]) queue(g);
    }
    refresh(to);
    for (auto n : m_.vv_range(to)) refresh(n);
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
  std::vector<double> cost_;   // per halfedge: its collapse's cost when last queued
  std::vector<char> queued_;   // per halfedge: a candidate (not popped since it was queued)
  std::vector<Key> key_;       // per vertex: its least queued outgoing halfedge
  std::vector<int> position_;  // per vertex: in heap_, -1 when not there
  OpenMesh::Utils::HeapT<VertexHandle, VertexHeapInterface> heap_;
  std::size_t faces_ = 0;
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
