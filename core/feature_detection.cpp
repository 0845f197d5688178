#include "core/feature_detection.h"

#include <algorithm>
#include <cmath>

#include "core/crease_scale.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/skeleton_file.h"
#include "core/twin_creases.h"

namespace dynremesh {

namespace {
Vec3 unit_face_normal(const Mesh& m, FaceHandle f) {
  auto h = m.halfedge_handle(f);
  const Vec3& a = m.point(m.from_vertex_handle(h));
  const Vec3& b = m.point(m.to_vertex_handle(h));
  const Vec3& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
  const Vec3 n = triangle_normal_unnormalized(a, b, c);
  const double len = n.norm();
  return len > 0 ? Vec3(n / len) : Vec3(0, 0, 0);
}
}  // namespace

double dihedral_angle_degrees(const Mesh& m, EdgeHandle e) {
  if (m.is_boundary(e)) return 0.0;
  const Vec3 n0 = unit_face_normal(m, m.face_handle(m.halfedge_handle(e, 0)));
  const Vec3 n1 = unit_face_normal(m, m.face_handle(m.halfedge_handle(e, 1)));
  if (n0.sqrnorm() == 0 || n1.sqrnorm() == 0) return 0.0;
  return std::acos(std::clamp(OpenMesh::dot(n0, n1), -1.0, 1.0)) * 180.0 / M_PI;
}

namespace {
// Removes dangling feature chains (from an end vertex with one feature edge to the next vertex
// with other than two) of fewer than `min_edges` edges or shorter than `min_length`, until none
// is left: on scanned surfaces noise makes a few isolated edges exceed any angle, and each would
// pin two corners.
void prune_spurs(const Mesh& d, std::vector<char>& feature, int min_edges, double min_length) {
  auto degree = [&](VertexHandle v) { return flagged_degree(d, feature, v); };
  // A chain of at least min_edges edges is kept unless min_length asks for its whole length.
  const std::size_t walk_limit =
      min_length > 0 ? d.n_edges() : static_cast<std::size_t>(std::max(min_edges, 0));
  for (bool changed = true; changed;) {
    changed = false;
    for (auto v : d.vertices()) {
      if (degree(v) != 1) continue;
      std::vector<EdgeHandle> chain;
      double length = 0;
      VertexHandle at = v;
      EdgeHandle came;
      while (chain.size() < walk_limit) {
        EdgeHandle next;
        for (auto h : d.voh_range(at))
          if (feature[d.edge_handle(h).idx()] && d.edge_handle(h) != came) next = d.edge_handle(h);
        if (!next.is_valid()) break;
        chain.push_back(next);
        length += d.calc_edge_length(next);
        came = next;
        const auto h = d.halfedge_handle(next, 0);
        at = d.from_vertex_handle(h) == at ? d.to_vertex_handle(h) : d.from_vertex_handle(h);
        if (degree(at) != 2) break;
      }
      if (static_cast<int>(chain.size()) >= min_edges && !(length < min_length)) continue;
      for (auto e : chain) feature[e.idx()] = 0;
      changed = true;
    }
  }
}

// Removes every connected group of feature edges whose total length is below `min_length`
// (closed loops and small networks that prune_spurs cannot reach: they have no free end).
void prune_short_groups(const Mesh& d, std::vector<char>& feature, double min_length) {
  std::vector<int> group(d.n_vertices(), -1);
  std::vector<double> length;
  std::vector<int> stack;
  for (auto e : d.edges()) {
    if (!feature[e.idx()]) continue;
    const int start = d.from_vertex_handle(d.halfedge_handle(e, 0)).idx();
    if (group[start] >= 0) continue;
    const int g = static_cast<int>(length.size());
    length.push_back(0);
    group[start] = g;
    stack.assign(1, start);
    while (!stack.empty()) {
      const VertexHandle v(stack.back());
      stack.pop_back();
      for (auto h : d.voh_range(v)) {
        if (!feature[d.edge_handle(h).idx()]) continue;
        const int w = d.to_vertex_handle(h).idx();
        if (v.idx() < w) length[g] += d.calc_edge_length(d.edge_handle(h));  // each edge once
        if (group[w] < 0) group[w] = g, stack.push_back(w);
      }
    }
  }
  for (auto e : d.edges())
    if (feature[e.idx()] &&
        length[group[d.from_vertex_handle(d.halfedge_handle(e, 0)).idx()]] < min_length)
      feature[e.idx()] = 0;
}

// A sliver of D lying along a crease has all three edges above any angle, doubling the crease;
// its longest edge goes, so the crease runs through the sliver's middle vertex only.
void undouble_creases(const Mesh& d, std::vector<char>& feature) {
  for (auto f : d.faces()) {
    EdgeHandle longest;
    double length = -1;
    int count = 0;
    for (auto h : d.fh_range(f)) {
      const auto e = d.edge_handle(h);
      count += feature[e.idx()];
      if (d.calc_edge_length(e) > length) length = d.calc_edge_length(e), longest = e;
    }
    if (count == 3) feature[longest.idx()] = 0;
  }
}

// A face of D with two sharp edges a-c, c-b and a third edge a-b that is not, where c lies
// within kDetourTolerance x |ab| of the segment a-b: a sliver along a crease whose noisy normal
// makes the crease look like a detour through c. The crease is taken along a-b; otherwise c
// becomes a corner (a bend) a sliver's height off the crease (block.obj: two corners 0.05 apart
// at a 1.5 target edge, a 0.08 degree triangle in the result). c must have no other sharp edge.
constexpr double kDetourTolerance = 0.1;

void straighten_sliver_detours(const Mesh& d, std::vector<char>& feature) {
  auto degree = [&](VertexHandle v) { return flagged_degree(d, feature, v); };
  for (auto f : d.faces()) {
    HalfedgeHandle shortcut;  // the face's one edge that is not sharp
    int sharp = 0;
    for (auto h : d.fh_range(f)) {
      if (feature[d.edge_handle(h).idx()])
        ++sharp;
      else
        shortcut = h;
    }
    if (sharp != 2) continue;
    const VertexHandle a = d.from_vertex_handle(shortcut), b = d.to_vertex_handle(shortcut);
    const VertexHandle c = d.to_vertex_handle(d.next_halfedge_handle(shortcut));
    const double ab = (d.point(b) - d.point(a)).norm();
    if (degree(c) != 2 ||
        !(distance_to_segment(d.point(c), d.point(a), d.point(b)) < kDetourTolerance * ab))
      continue;
    for (auto h : d.fh_range(f)) feature[d.edge_handle(h).idx()] = 0;
    feature[d.edge_handle(shortcut).idx()] = 1;
  }
}

// A crease whose dihedral angle wavers around the threshold is cut into pieces (block.obj's
// box edges: 52, 38, 37, 40 degrees in a row). From every free end, a walk of at most
// kMaxGapEdges edges, each above half the angle and turning less than kGapTurnDegrees from the
// last, that reaches another sharp edge closes the gap (hysteresis thresholding, as Canny's edge
// detector does). Walks that reach nothing are not kept, so noise does not grow into spurs.
constexpr int kMaxGapEdges = 3;
constexpr double kGapTurnDegrees = 30.0;

void close_gaps(const Mesh& d, std::vector<char>& feature, double angle_degrees) {
  auto degree = [&](VertexHandle v) { return flagged_degree(d, feature, v); };
  const double cos_turn = std::cos(kGapTurnDegrees * M_PI / 180.0);
  for (auto v : d.vertices()) {
    if (degree(v) != 1) continue;
    HalfedgeHandle in;  // the sharp edge arriving at v
    for (auto h : d.vih_range(v))
      if (feature[d.edge_handle(h).idx()]) in = h;
    std::vector<EdgeHandle> path;
    VertexHandle at = v;
    Vec3 dir = (d.point(v) - d.point(d.from_vertex_handle(in))).normalized();
    bool reached = false;
    while (!reached && static_cast<int>(path.size()) < kMaxGapEdges) {
      HalfedgeHandle best;
      double best_cos = cos_turn;
      for (auto h : d.voh_range(at)) {
        const auto e = d.edge_handle(h);
        if (feature[e.idx()] || dihedral_angle_degrees(d, e) <= 0.5 * angle_degrees) continue;
        const double c =
            OpenMesh::dot((d.point(d.to_vertex_handle(h)) - d.point(at)).normalized(), dir);
        if (c > best_cos) best_cos = c, best = h;
      }
      if (!best.is_valid()) break;
      path.push_back(d.edge_handle(best));
      dir = (d.point(d.to_vertex_handle(best)) - d.point(at)).normalized();
      at = d.to_vertex_handle(best);
      reached = degree(at) > 0;
    }
    if (reached)
      for (auto e : path) feature[e.idx()] = 1;
  }
}
}  // namespace

SkeletonSpec detect_features(const Mesh& d, double angle_degrees, int min_spur_edges,
                             double min_length) {
  std::vector<char> feature(d.n_edges(), 0);
  for (auto e : d.edges())
    feature[e.idx()] = !d.status(e).deleted() && dihedral_angle_degrees(d, e) > angle_degrees;
  // Detours first, on the raw flags: a sliver with all three edges sharp is undoubled instead
  // (its crease runs through the middle vertex; straightening after undoubling would undo that).
  straighten_sliver_detours(d, feature);
  undouble_creases(d, feature);
  close_gaps(d, feature, angle_degrees);
  merge_twin_creases(d, feature);
  // A result of edges about min_length long sees D at that scale: a crease counts only when its
  // sides, half an edge deep, still meet at the angle (crease_scale.h).
  if (min_length > 0) drop_creases_flat_at_scale(d, feature, angle_degrees, min_length / 2);
  if (min_spur_edges > 1 || min_length > 0) prune_spurs(d, feature, min_spur_edges, min_length);
  if (min_length > 0) prune_short_groups(d, feature, min_length);
  SkeletonSpec spec;
  for (auto e : d.edges()) {
    if (!feature[e.idx()]) continue;
    const auto h = d.halfedge_handle(e, 0);
    spec.bone_edges.emplace_back(d.from_vertex_handle(h).idx(), d.to_vertex_handle(h).idx());
  }
  return spec;
}

FeatureOptions FeatureOptions::parse(const std::string& value, double angle_degrees) {
  FeatureOptions o;
  o.angle_degrees = angle_degrees;
  if (value == "auto")
    o.mode = Mode::Auto;
  else if (value == "none")
    o.mode = Mode::None;
  else
    o.mode = Mode::File, o.file = value;
  return o;
}

SkeletonSpec select_features(const Mesh& d, const FeatureOptions& options) {
  switch (options.mode) {
    case FeatureOptions::Mode::None:
      return {};
    case FeatureOptions::Mode::File:
      return read_skeleton_file(options.file, d.n_vertices());
    case FeatureOptions::Mode::Auto:
      if (!(options.angle_degrees > 0 && options.angle_degrees < 180))
        throw InputError("--feature-angle must be between 0 and 180 degrees, got " +
                         std::to_string(options.angle_degrees));
      if (!(options.min_length >= 0))
        throw InputError("the shortest feature length must be >= 0, got " +
                         std::to_string(options.min_length));
      return detect_features(d, options.angle_degrees, options.min_spur_edges, options.min_length);
  }
  return {};
}

}  // namespace dynremesh
