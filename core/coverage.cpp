#include "core/coverage.h"

#include <algorithm>
#include <array>
#include <vector>

#include "core/parallel_for.h"

namespace dynremesh {

namespace {
double share_of(const Coverage& c, std::size_t k) {
  return k < c.shares.size() ? c.shares[k] : 0.0;
}

bool has_shares(const Coverage& c) { return c.shares.size() == c.faces.size(); }

// The union of two sets (sorted), shares of a D face in both added: A(a) + A(b) = sum of the
// D areas times the summed shares, so the merged face still rescales with D (rescale). A set
// without shares (restored from a service checkpoint, which stores faces and area) makes a union
// without them: it is measured again when D moves.
Coverage merged(const Coverage& a, const Coverage& b) {
  Coverage c;
  std::size_t i = 0, j = 0;
  while (i < a.faces.size() || j < b.faces.size()) {
    const bool take_a = j == b.faces.size() || (i < a.faces.size() && a.faces[i] <= b.faces[j]);
    const bool take_b = i == a.faces.size() || (j < b.faces.size() && b.faces[j] <= a.faces[i]);
    c.faces.push_back(take_a ? a.faces[i] : b.faces[j]);
    c.shares.push_back((take_a ? share_of(a, i++) : 0.0) + (take_b ? share_of(b, j++) : 0.0));
  }
  c.area = a.area + b.area;
  if (!has_shares(a) || !has_shares(b)) c.shares.clear();
  return c;
}

// Scales a coverage's area and shares alike (a set handed on to several faces).
void scale(Coverage& c, double s) {
  c.area *= s;
  for (double& x : c.shares) x *= s;
}

bool inside(const Vec2& p, const Vec2 (&tri)[3]) {
  return orient2d(tri[0], tri[1], p) >= 0 && orient2d(tri[1], tri[2], p) >= 0 &&
         orient2d(tri[2], tri[0], p) >= 0;
}

// Area of (domain triangle t) ∩ (M triangle tri), with the two cheap cases first: a domain
// triangle inside tri counts whole, tri inside a domain triangle counts whole.
double overlap_area(const Vec2 (&t)[3], const Vec2 (&tri)[3]) {
  if (inside(t[0], tri) && inside(t[1], tri) && inside(t[2], tri))
    return 0.5 * orient2d(t[0], t[1], t[2]);
  if (inside(tri[0], t) && inside(tri[1], t) && inside(tri[2], t))
    return 0.5 * orient2d(tri[0], tri[1], tri[2]);
  return clipped_area(t, tri);
}
}  // namespace

namespace {
using Box = std::array<double, 4>;  // min x, min y, max x, max y

// Adds local face i's share of `tri` (t: its corners) to `out`; returns the parameter area of the
// overlap.
double add_overlap(const Domain& d, const LocalParam& param, int i, const Vec2 (&t)[3],
                   const Vec2 (&tri)[3], Coverage& out) {
  const double a = overlap_area(t, tri);
  if (a <= 0) return 0;
  const double face_area_2d = 0.5 * orient2d(t[0], t[1], t[2]);
  out.faces.push_back(param.domain_face(i));
  out.shares.push_back(a / face_area_2d);
  out.area += d.area(param.domain_face(i)) * out.shares.back();
  return a;
}
}  // namespace

void CoverageCandidates::assign(const LocalParam& param, std::span<const int> local_faces) {
  if (faces.data() != local_faces.data()) faces.assign(local_faces.begin(), local_faces.end());
  corners.resize(faces.size());
  boxes.resize(faces.size());
  for (std::size_t k = 0; k < faces.size(); ++k) {
    Vec2 t[3];
    param.triangle(faces[k], t);
    corners[k] = {t[0], t[1], t[2]};
    boxes[k] = LocalParam::box_of(t);
  }
}

void CoverageCandidates::find(const LocalParam& param, const std::array<double, 4>& box) {
  if (param.has_grid()) {
    param.faces_near(box, faces);
    assign(param, faces);
    return;
  }
  // A small map (every local map but a region's): faces_near's scan, keeping the corners and box
  // it reads of each face found instead of reading them again (the same faces, in order).
  faces.clear();
  corners.clear();
  boxes.clear();
  param.scan_faces_near(box, [&](int i, const Vec2(&t)[3], const std::array<double, 4>& b) {
    faces.push_back(i);
    corners.push_back({t[0], t[1], t[2]});
    boxes.push_back(b);
  });
}

double measure_coverage(const Domain& d, const LocalParam& param, const Vec2 (&tri)[3],
                        Coverage& out) {
  thread_local CoverageCandidates near;  // the hot path: no allocation per measured triangle
  near.find(param, LocalParam::box_of(tri));
  return measure_coverage(d, param, tri, near, out);
}

double measure_coverage(const Domain& d, const LocalParam& param, const Vec2 (&tri)[3],
                        const CoverageCandidates& candidates, Coverage& out) {
  out.faces.clear();
  out.shares.clear();
  out.area = 0;
  const double tri_area = 0.5 * orient2d(tri[0], tri[1], tri[2]);
  if (!(tri_area > 0)) return 1.0;  // degenerate (e.g. just split): covers nothing (thesis 3.2)
  const Box box = LocalParam::box_of(tri);
  double covered = 0;
  for (std::size_t k = 0; k < candidates.faces.size(); ++k) {
    if (!LocalParam::boxes_overlap(candidates.boxes[k], box)) continue;
    const auto& c = candidates.corners[k];
    const Vec2 t[3] = {c[0], c[1], c[2]};
    covered += add_overlap(d, param, candidates.faces[k], t, tri, out);
  }
  return covered / tri_area;  // faces() of a LocalParam are sorted, so out.faces is too
}

CoverageStore::CoverageStore(Mesh& mesh) : mesh_(mesh) {
  mesh_.add_property(prop_, "coverage");
  mesh_.add_property(area_, "coverage_area");
  mesh_.add_property(over_moved_, "coverage_over_moved");
}
CoverageStore::~CoverageStore() {
  mesh_.remove_property(over_moved_);
  mesh_.remove_property(area_);
  mesh_.remove_property(prop_);
}

double CoverageStore::ring_area(VertexHandle v) const {
  double sum = 0;
  for (auto f : mesh_.vf_range(v)) sum += mesh_.property(area_, f);
  return sum;
}

void CoverageStore::ring_faces(VertexHandle v,
                               boost::container::small_vector_base<int>& out) const {
  for (auto f : mesh_.vf_range(v)) {
    const auto& c = coverage(f).faces;
    out.insert(out.end(), c.begin(), c.end());
  }
}

void CoverageStore::post_move(const OpData&) {
  if (!paused_)
    for (auto& [f, c] : pending_) set(f, std::move(c));
  pending_.clear();
}

bool CoverageStore::pre_split(const OpData& d) {
  if (paused_) return true;
  const auto h = mesh_.halfedge_handle(d.edge, 0);
  const auto o = mesh_.opposite_halfedge_handle(h);
  saved_[0] = mesh_.is_boundary(h) ? Coverage{} : coverage(mesh_.face_handle(h));
  saved_[1] = mesh_.is_boundary(o) ? Coverage{} : coverage(mesh_.face_handle(o));
  return true;
}

void CoverageStore::post_split(const OpData& d) {
  if (paused_) return;
  // The new vertex sits on its parent, so the faces holding both are degenerate and cover
  // nothing; each other face is its pre-split face and keeps that face's set (thesis 3.2).
  const VertexHandle parent = d.vertex;
  for (auto f : mesh_.vf_range(d.new_vertex)) {
    bool has_parent = false, has_c = false;
    for (auto v : mesh_.fv_range(f)) {
      has_parent |= v == parent;
      has_c |= v == d.quad[2];
    }
    if (has_parent) {
      set(f, Coverage{});
    } else {
      set(f, has_c ? saved_[0] : saved_[1]);
    }
  }
}

bool CoverageStore::pre_collapse(const OpData& d) {
  if (paused_) return true;
  for (int k = 0; k < 2; ++k)
    saved_[k] = d.removed_faces[k].is_valid() ? coverage(d.removed_faces[k]) : Coverage{};
  return true;
}

void CoverageStore::post_collapse(const OpData& d) {
  if (paused_) return;
  // The removed triangles hand their domain triangles to their neighbours around the kept
  // vertex (thesis 3.2); the relaxation of the kept vertex right after refines them.
  const VertexHandle kept = d.quad[1];
  for (int k = 0; k < 2; ++k) {
    const VertexHandle opposite = d.quad[2 + k];
    if (!opposite.is_valid() || saved_[k].faces.empty()) continue;
    for (auto f : mesh_.vf_range(kept)) {
      bool has_opposite = false;
      for (auto v : mesh_.fv_range(f)) has_opposite |= v == opposite;
      if (!has_opposite) continue;
      Coverage half = saved_[k];
      scale(half, 0.5);  // two neighbours share the removed triangle's area
      set(f, merged(coverage(f), half));
      if (track_merged_) merged_.push_back(f);
    }
  }
}

bool CoverageStore::pre_flip(const OpData& d) {
  if (paused_) return true;
  const auto h = mesh_.halfedge_handle(d.edge, 0);
  saved_[0] = coverage(mesh_.face_handle(h));
  saved_[1] = coverage(mesh_.face_handle(mesh_.opposite_halfedge_handle(h)));
  return true;
}

void CoverageStore::post_flip(const OpData& d) {
  if (paused_) return;
  // Both new triangles lie in the union of the old pair: each gets the union with half the area.
  Coverage both = merged(saved_[0], saved_[1]);
  scale(both, 0.5);
  const auto h = mesh_.halfedge_handle(d.edge, 0);
  set(mesh_.face_handle(h), both);
  set(mesh_.face_handle(mesh_.opposite_halfedge_handle(h)), both);
  if (track_merged_) {
    merged_.push_back(mesh_.face_handle(h));
    merged_.push_back(mesh_.face_handle(mesh_.opposite_halfedge_handle(h)));
  }
}

void CoverageStore::post_face_split(const OpData& d) {
  if (paused_) return;
  // Three children share the parent's set; the area is split by their 3D areas.
  std::vector<FaceHandle> children(mesh_.vf_range(d.new_vertex).begin(),
                                   mesh_.vf_range(d.new_vertex).end());
  Coverage parent;
  for (auto f : children) parent = merged(parent, coverage(f));
  double total = 0;
  for (auto f : children) total += mesh_.calc_face_area(f);
  for (auto f : children) {
    Coverage c = parent;
    const double part = mesh_.calc_face_area(f);
    c.area = total > 0 ? parent.area * part / total : parent.area / 3;
    for (double& x : c.shares) x = total > 0 ? x * part / total : x / 3;
    set(f, std::move(c));
  }
}

bool CoverageStore::rescale(FaceHandle f, const Domain& d) {
  Coverage& c = mesh_.property(prop_, f);
  if (!has_shares(c)) return false;
  // The sum in measure_coverage's order and form, so it is bit for bit a new measurement.
  c.area = 0;
  for (std::size_t k = 0; k < c.faces.size(); ++k) c.area += d.area(c.faces[k]) * c.shares[k];
  mesh_.property(area_, f) = c.area;
  return true;
}

void CoverageStore::domain_moved(const DomainChange& change) {
  if (paused_) return;
  // Every face of M is looked at (an edit of a 20k-vertex region of igea: 5 ms of each update on
  // one core), in chunks on the change's threads; the chunks' lists join in face order, as one
  // pass over the faces would make them.
  constexpr std::size_t kChunk = 8192;
  const std::size_t n = mesh_.n_faces();
  std::vector<std::vector<FaceHandle>> found((n + kChunk - 1) / kChunk);
  const auto set = static_cast<std::int64_t>(change.moved_set);
  for_each_chunk(n, kChunk, change.threads, [&](std::size_t c, std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      const FaceHandle f(static_cast<int>(i));
      std::int64_t& over = mesh_.property(over_moved_, f);
      if (set != 0 && over == -set) continue;
      if (mesh_.status(f).deleted()) continue;
      if (set == 0 || over != set) {
        const auto& faces = coverage(f).faces;
        const bool any =
            std::any_of(faces.begin(), faces.end(), [&](int g) { return change.changed(g); });
        over = any ? set : -set;
        if (!any) continue;
      }
      found[c].push_back(f);
    }
  });
  for (const auto& part : found) stale_.insert(stale_.end(), part.begin(), part.end());
}

}  // namespace dynremesh
