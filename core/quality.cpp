#include "core/quality.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <numeric>
#include <vector>

#include "core/aabb_tree.h"
#include "core/geometry.h"
#include "core/self_intersections.h"
#include "core/surface_sampling.h"

namespace dynremesh {

namespace {

using OpenMesh::cross;
using OpenMesh::dot;

constexpr double kRadToDeg = 180.0 / M_PI;

// Angle between two vectors in [0, π]; atan2 stays accurate near 0 and π where acos does not.
double angle_between(const Vec3& u, const Vec3& v) {
  return std::atan2(cross(u, v).norm(), dot(u, v));
}

double longest_edge(const Vec3& a, const Vec3& b, const Vec3& c) {
  return std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
}

// Degenerate: a zero-length edge, or an area below rounding noise relative to the longest edge
// (|ab × ac| = 2A <= 1e-12·h² means the smallest angle is about 1e-12 rad or less).
bool is_degenerate(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double h = longest_edge(a, b, c);
  const double shortest = std::min({(b - a).norm(), (c - b).norm(), (a - c).norm()});
  return !(shortest > 0.0) || !(cross(b - a, c - a).norm() > 1e-12 * h * h);
}

// Unit normal, or the zero vector for a degenerate triangle.
Vec3 unit_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(b - a, c - a);
  const double len = n.norm();
  return len > 0.0 ? Vec3(n / len) : Vec3(0.0, 0.0, 0.0);
}

// An edge still bounds a face (edges left with no face count as removed).
bool edge_in_use(const Mesh& mesh, EdgeHandle e) {
  return !mesh.is_boundary(mesh.halfedge_handle(e, 0)) ||
         !mesh.is_boundary(mesh.halfedge_handle(e, 1));
}

// A vertex with no non-deleted face around it.
bool vertex_isolated(const Mesh& mesh, VertexHandle v) {
  if (mesh.is_isolated(v)) return true;
  for (const auto f : mesh.vf_range(v))
    if (!mesh.status(f).deleted()) return false;
  return true;
}

std::size_t count_faces(const Mesh& mesh) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto f : mesh.faces()) ++n;
  return n;
}

// Logs the wall and CPU time since the previous call at debug level (cheap, and the only way to
// see where a slow report spends its time; CPU time stays meaningful on a loaded machine).
class StageTimer {
 public:
  void done(const char* stage) {
    const auto now = std::chrono::steady_clock::now();
    const std::clock_t cpu_now = std::clock();
    spdlog::debug("quality: {} took {:.3f} s ({:.3f} s CPU)", stage,
                  std::chrono::duration<double>(now - last_).count(),
                  static_cast<double>(cpu_now - last_cpu_) / CLOCKS_PER_SEC);
    last_ = now;
    last_cpu_ = cpu_now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
  std::clock_t last_cpu_ = std::clock();
};

double percent(std::size_t part, std::size_t whole) {
  return whole == 0 ? 0.0 : 100.0 * static_cast<double>(part) / static_cast<double>(whole);
}

double surface_area(const Mesh& mesh) {
  double area = 0.0;
  for (const auto f : mesh.faces()) {
    const auto c = face_corners(mesh, f);
    area += 0.5 * cross(c[1] - c[0], c[2] - c[0]).norm();
  }
  return area;
}

std::size_t area_sample_count(const Mesh& mesh, double diagonal, const QualityOptions& options) {
  const std::size_t n_faces = count_faces(mesh);
  if (n_faces == 0) return 0;
  double by_density = 0.0;
  if (diagonal > 0.0)
    by_density =
        static_cast<double>(options.samples_per_diag2) * surface_area(mesh) / (diagonal * diagonal);
  const double floor_count =
      static_cast<double>(std::max<std::size_t>(10 * n_faces, options.min_samples));
  const double n =
      std::min(std::max(by_density, floor_count), static_cast<double>(options.max_samples));
  return static_cast<std::size_t>(n);
}

// Area samples followed by every (non-isolated) vertex.
DirectedDistance directed_distance(const Mesh& from, const AabbTree& to, double diagonal,
                                   const QualityOptions& options, double& sum_sqr) {
  std::vector<Vec3> points =
      sample_surface(from, area_sample_count(from, diagonal, options), options.seed);
  const std::size_t area_samples = points.size();
  for (const auto v : from.vertices())
    if (!vertex_isolated(from, v)) points.push_back(from.point(v));
  const OneSidedDistance d = one_sided_distance(points, to);
  sum_sqr = d.rms * d.rms * static_cast<double>(d.samples);
  return {d.max, d.mean, d.rms, area_samples, points.size() - area_samples};
}

// Boundary loops: follow next() around each unvisited boundary halfedge.
std::size_t count_boundary_loops(const Mesh& mesh) {
  std::vector<char> visited(mesh.n_halfedges(), 0);
  std::size_t loops = 0;
  for (const auto h : mesh.halfedges()) {
    if (visited[h.idx()] || !mesh.is_boundary(h) || !edge_in_use(mesh, mesh.edge_handle(h)))
      continue;
    ++loops;
    // The step bound guards against a corrupt next() cycle that never returns to h.
    auto g = h;
    for (std::size_t steps = 0; steps < mesh.n_halfedges() && !visited[g.idx()]; ++steps) {
      visited[g.idx()] = 1;
      g = mesh.next_halfedge_handle(g);
    }
  }
  return loops;
}

std::size_t find_root(std::vector<std::size_t>& parent, std::size_t i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];  // path halving
    i = parent[i];
  }
  return i;
}

std::size_t count_components(const Mesh& mesh) {
  std::vector<std::size_t> parent(mesh.n_vertices());
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  for (const auto f : mesh.faces()) {
    auto it = mesh.cfv_begin(f);
    const std::size_t first = find_root(parent, it->idx());
    for (++it; it.is_valid(); ++it) {
      const std::size_t r = find_root(parent, it->idx());
      if (r != first) parent[r] = first;
    }
  }
  std::size_t components = 0;
  for (const auto v : mesh.vertices())
    if (!vertex_isolated(mesh, v) &&
        find_root(parent, v.idx()) == static_cast<std::size_t>(v.idx()))
      ++components;
  return components;
}

nlohmann::json element_json(const ElementQuality& e) {
  nlohmann::json edge = {{"mean", e.mean_edge_length},
                         {"cv", e.edge_length_cv},
                         {"min", e.min_edge_length},
                         {"max", e.max_edge_length}};
  if (e.percent_edges_in_target_band)
    edge["percent_in_target_band"] = *e.percent_edges_in_target_band;
  return {
      {"vertices", e.vertices},
      {"faces", e.faces},
      {"edges", e.edges},
      {"degenerate_faces", e.degenerate_faces},
      {"isolated_vertices", e.isolated_vertices},
      {"angles",
       {{"min_deg", e.min_angle},
        {"max_deg", e.max_angle},
        {"mean_min_deg", e.mean_min_angle},
        {"percent_min_below_30", e.percent_min_angle_below_30}}},
      {"triangle_quality", {{"min", e.min_triangle_quality}, {"mean", e.mean_triangle_quality}}},
      {"valence",
       {{"interior_vertices", e.interior_vertices},
        {"boundary_vertices", e.boundary_vertices},
        {"percent_interior_6", e.percent_interior_valence_6},
        {"percent_boundary_4", e.percent_boundary_valence_4},
        {"mean_interior_deviation", e.mean_interior_valence_deviation}}},
      {"edge_length", edge}};
}

nlohmann::json topology_json(const TopologySummary& t) {
  nlohmann::json j = {{"euler_characteristic", t.euler_characteristic},
                      {"boundary_loops", t.boundary_loops},
                      {"components", t.components}};
  if (t.self_intersections) j["self_intersections"] = *t.self_intersections;
  return j;
}

}  // namespace

double bbox_diagonal(const Mesh& mesh) {
  Box3 box;
  for (const auto v : mesh.vertices())
    if (!vertex_isolated(mesh, v)) box.add(mesh.point(v));
  return box.diagonal();
}

double triangle_quality(const Vec3& a, const Vec3& b, const Vec3& c) {
  if (is_degenerate(a, b, c)) return 0.0;
  const double la = (c - b).norm(), lb = (a - c).norm(), lc = (b - a).norm();
  const double s = 0.5 * (la + lb + lc);
  const double h = std::max({la, lb, lc});
  const double area = 0.5 * cross(b - a, c - a).norm();
  return (6.0 / std::sqrt(3.0)) * area / (s * h);
}

FaceFigures face_figures(const Mesh& mesh, FaceHandle f) {
  const auto [a, b, c] = face_corners(mesh, f);
  FaceFigures out;
  out.quality = triangle_quality(a, b, c);
  if (is_degenerate(a, b, c)) return out;
  const double angles[3] = {angle_between(b - a, c - a) * kRadToDeg,
                            angle_between(c - b, a - b) * kRadToDeg,
                            angle_between(a - c, b - c) * kRadToDeg};
  out.min_angle = std::min({angles[0], angles[1], angles[2]});
  out.max_angle = std::max({angles[0], angles[1], angles[2]});
  return out;
}

std::optional<int> valence_in_use(const Mesh& mesh, VertexHandle v) {
  if (vertex_isolated(mesh, v)) return std::nullopt;
  int valence = 0;
  for (const auto e : mesh.ve_range(v))
    if (edge_in_use(mesh, e)) ++valence;
  return valence;
}

std::optional<double> edge_length_in_use(const Mesh& mesh, EdgeHandle e) {
  if (!edge_in_use(mesh, e)) return std::nullopt;
  return mesh.calc_edge_length(e);
}

ElementQuality element_quality(const Mesh& mesh, std::optional<double> target_edge) {
  ElementQuality q;

  // Faces: angles and triangle quality.
  double sum_min_angle = 0.0, sum_quality = 0.0;
  std::size_t below_30 = 0, regular_faces = 0;
  q.min_angle = std::numeric_limits<double>::infinity();
  q.min_triangle_quality = std::numeric_limits<double>::infinity();
  for (const auto f : mesh.faces()) {
    ++q.faces;
    const FaceFigures ff = face_figures(mesh, f);
    sum_quality += ff.quality;
    q.min_triangle_quality = std::min(q.min_triangle_quality, ff.quality);
    if (!ff.min_angle) {
      ++q.degenerate_faces;
      continue;
    }
    const double lo = *ff.min_angle, hi = *ff.max_angle;
    q.min_angle = std::min(q.min_angle, lo);
    q.max_angle = std::max(q.max_angle, hi);
    sum_min_angle += lo;
    if (lo < 30.0) ++below_30;
    ++regular_faces;
  }
  if (regular_faces == 0) q.min_angle = 0.0;
  if (q.faces == 0) q.min_triangle_quality = 0.0;
  q.mean_min_angle = regular_faces ? sum_min_angle / static_cast<double>(regular_faces) : 0.0;
  q.percent_min_angle_below_30 = percent(below_30, regular_faces);
  q.mean_triangle_quality = q.faces ? sum_quality / static_cast<double>(q.faces) : 0.0;

  // Vertices: valence.
  std::size_t interior_6 = 0, boundary_4 = 0;
  double sum_deviation = 0.0;
  for (const auto v : mesh.vertices()) {
    ++q.vertices;
    // Counts only edges that still bound a face, like the Euler characteristic does.
    const std::optional<int> in_use = valence_in_use(mesh, v);
    if (!in_use) {
      ++q.isolated_vertices;
      continue;
    }
    const int valence = *in_use;
    if (mesh.is_boundary(v)) {
      ++q.boundary_vertices;
      if (valence == 4) ++boundary_4;
    } else {
      ++q.interior_vertices;
      if (valence == 6) ++interior_6;
      sum_deviation += std::abs(valence - 6);
    }
  }
  q.percent_interior_valence_6 = percent(interior_6, q.interior_vertices);
  q.percent_boundary_valence_4 = percent(boundary_4, q.boundary_vertices);
  q.mean_interior_valence_deviation =
      q.interior_vertices ? sum_deviation / static_cast<double>(q.interior_vertices) : 0.0;

  // Edges: length statistics. Two passes (mean, then spread) rather than the sum-of-squares
  // shortcut, which loses precision when lengths are nearly equal.
  std::vector<double> lengths;
  lengths.reserve(mesh.n_edges());
  for (const auto e : mesh.edges())
    if (const auto l = edge_length_in_use(mesh, e)) lengths.push_back(*l);
  q.edges = lengths.size();
  if (!lengths.empty()) {
    double sum = 0.0;
    q.min_edge_length = std::numeric_limits<double>::infinity();
    for (double l : lengths) {
      sum += l;
      q.min_edge_length = std::min(q.min_edge_length, l);
      q.max_edge_length = std::max(q.max_edge_length, l);
    }
    q.mean_edge_length = sum / static_cast<double>(lengths.size());
    double sum_sqr_dev = 0.0;
    for (double l : lengths) sum_sqr_dev += (l - q.mean_edge_length) * (l - q.mean_edge_length);
    const double stddev = std::sqrt(sum_sqr_dev / static_cast<double>(lengths.size()));
    q.edge_length_cv = q.mean_edge_length > 0.0 ? stddev / q.mean_edge_length : 0.0;
  }
  if (target_edge) {
    const double lo = 4.0 / 5.0 * *target_edge, hi = 4.0 / 3.0 * *target_edge;
    const auto in_band = static_cast<std::size_t>(std::count_if(
        lengths.begin(), lengths.end(), [&](double l) { return lo <= l && l <= hi; }));
    q.percent_edges_in_target_band = percent(in_band, lengths.size());
  }
  return q;
}

TopologySummary topology_summary(const Mesh& mesh) {
  TopologySummary t;
  long v = 0, e = 0;
  const long f = static_cast<long>(count_faces(mesh));
  for (const auto vh : mesh.vertices())
    if (!vertex_isolated(mesh, vh)) ++v;
  for (const auto eh : mesh.edges())
    if (edge_in_use(mesh, eh)) ++e;
  t.euler_characteristic = v - e + f;
  t.boundary_loops = count_boundary_loops(mesh);
  t.components = count_components(mesh);
  return t;
}

QualityReport quality(const Mesh& original, const Mesh& result, std::optional<double> target_edge,
                      const QualityOptions& options) {
  StageTimer timer;
  QualityReport r;
  r.target_edge = target_edge;
  r.original = element_quality(original, target_edge);
  r.result = element_quality(result, target_edge);
  timer.done("element statistics");

  // One tree per mesh, shared by the distance, normal and self-intersection queries.
  const AabbTree original_tree(original);
  const AabbTree result_tree(result);
  timer.done("AABB trees");

  // Distances, both ways.
  r.bbox_diagonal = bbox_diagonal(original);
  double sum_sqr_forward = 0.0, sum_sqr_backward = 0.0;
  r.result_to_original =
      directed_distance(result, original_tree, r.bbox_diagonal, options, sum_sqr_forward);
  r.original_to_result =
      directed_distance(original, result_tree, r.bbox_diagonal, options, sum_sqr_backward);
  timer.done("distances");
  r.hausdorff = std::max(r.result_to_original.max, r.original_to_result.max);
  const std::size_t n_all = r.result_to_original.area_samples +
                            r.result_to_original.vertex_samples +
                            r.original_to_result.area_samples + r.original_to_result.vertex_samples;
  r.rms =
      n_all ? std::sqrt((sum_sqr_forward + sum_sqr_backward) / static_cast<double>(n_all)) : 0.0;

  // Normal deviation and fold-overs, against the original face nearest to each result centroid.
  std::vector<Vec3> original_normals(original.n_faces(), Vec3(0.0, 0.0, 0.0));
  for (const auto f : original.faces()) {
    const auto c = face_corners(original, f);
    original_normals[f.idx()] = unit_normal(c[0], c[1], c[2]);
  }
  double weighted_deviation = 0.0, total_weight = 0.0;
  if (!original_tree.empty()) {
    for (const auto f : result.faces()) {
      const auto c = face_corners(result, f);
      if (is_degenerate(c[0], c[1], c[2])) continue;
      const Vec3 n = unit_normal(c[0], c[1], c[2]);
      const auto hit = original_tree.closest_point((c[0] + c[1] + c[2]) / 3.0);
      const Vec3& m = original_normals[hit.face.idx()];
      if (m.sqrnorm() == 0.0) continue;  // nearest original face is degenerate: no reference
      const double deviation = angle_between(n, m) * kRadToDeg;
      const double area = 0.5 * cross(c[1] - c[0], c[2] - c[0]).norm();
      weighted_deviation += area * deviation;
      total_weight += area;
      r.max_normal_deviation = std::max(r.max_normal_deviation, deviation);
      if (dot(n, m) < 0.0) {
        ++r.fold_overs;
        const Vec3 at = (c[0] + c[1] + c[2]) / 3.0;
        spdlog::debug("fold-over: result face {} at ({}, {}, {}) opposes original face {}", f.idx(),
                      at[0], at[1], at[2], hit.face.idx());
      }
    }
  }
  r.mean_normal_deviation = total_weight > 0.0 ? weighted_deviation / total_weight : 0.0;

  timer.done("normals");

  // Topology.
  r.original_topology = topology_summary(original);
  r.result_topology = topology_summary(result);
  r.topology_matches =
      r.original_topology.euler_characteristic == r.result_topology.euler_characteristic &&
      r.original_topology.boundary_loops == r.result_topology.boundary_loops &&
      r.original_topology.components == r.result_topology.components;
  if (options.self_intersections) {
    r.original_topology.self_intersections = count_self_intersections(original, original_tree);
    r.result_topology.self_intersections = count_self_intersections(result, result_tree);
  }
  timer.done("topology");
  if (options.feature_angle) {
    r.feature_fidelity =
        dynremesh::feature_fidelity(original, result, *options.feature_angle, r.bbox_diagonal);
    timer.done("feature fidelity");
  }
  return r;
}

nlohmann::json QualityReport::to_json() const {
  const auto relative = [this](double d) { return bbox_diagonal > 0.0 ? d / bbox_diagonal : 0.0; };
  const auto directed_json = [&](const DirectedDistance& d) {
    return nlohmann::json{{"max", d.max},
                          {"max_relative", relative(d.max)},
                          {"mean", d.mean},
                          {"mean_relative", relative(d.mean)},
                          {"rms", d.rms},
                          {"rms_relative", relative(d.rms)},
                          {"area_samples", d.area_samples},
                          {"vertex_samples", d.vertex_samples}};
  };
  nlohmann::json j;
  j["target_edge"] = target_edge ? nlohmann::json(*target_edge) : nlohmann::json(nullptr);
  j["original"] = element_json(original);
  j["result"] = element_json(result);
  j["distance"] = {{"bbox_diagonal", bbox_diagonal},
                   {"hausdorff", hausdorff},
                   {"hausdorff_relative", relative(hausdorff)},
                   {"rms", rms},
                   {"rms_relative", relative(rms)},
                   {"result_to_original", directed_json(result_to_original)},
                   {"original_to_result", directed_json(original_to_result)}};
  j["normals"] = {{"mean_deviation_deg", mean_normal_deviation},
                  {"max_deviation_deg", max_normal_deviation},
                  {"mean_weighting", "result face area"},
                  {"fold_overs", fold_overs}};
  j["topology"] = {{"original", topology_json(original_topology)},
                   {"result", topology_json(result_topology)},
                   {"match", topology_matches}};
  if (feature_fidelity) {
    const auto& f = *feature_fidelity;
    j["feature_fidelity"] = {
        {"feature_angle_deg", f.feature_angle},
        {"original_feature_edges", f.original_feature_edges},
        {"result_feature_edges", f.result_feature_edges},
        {"samples", f.samples},
        {"missed", f.missed},
        {"percent_missed", f.percent_missed},
        {"fold_faces", f.fold_faces},
        {"fold_samples", f.fold_samples},
        {"fold_missed", f.fold_missed},
        {"percent_missed_off_folds", f.percent_missed_off_folds},
        {"max_distance", f.max_distance ? nlohmann::json(*f.max_distance) : nlohmann::json()},
        {"max_distance_relative",
         f.max_distance ? nlohmann::json(relative(*f.max_distance)) : nlohmann::json()}};
  }
  return j;
}

}  // namespace dynremesh
