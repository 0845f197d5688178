// From polygon soup to validated Mesh. The steps run in the order in which each one can rely on
// the previous: coordinates, index ranges and triangulation, degenerate and duplicate faces, edge
// use (non-manifold edges, orientation), vertex fans (non-manifold vertices), and finally the
// OpenMesh build. Each step either throws (the policy refuses the defect) or repairs and counts.
#include "core/validation.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <queue>
#include <sstream>
#include <unordered_map>

#include "core/errors.h"

namespace dynremesh {
namespace {

struct Triangle {
  std::array<std::uint32_t, 3> v;
  std::size_t polygon;  // index of the polygon in the file it came from
};

std::vector<std::int64_t> corners_of(const Triangle& t) { return {t.v[0], t.v[1], t.v[2]}; }

std::string count_of(std::size_t n, const std::string& singular, const std::string& plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

// Step 1. Returns one flag per point: true if any coordinate is NaN or infinite.
std::vector<char> check_coordinates(const PolygonSoup& soup, const LoadOptions& options,
                                    ValidationReport& report) {
  std::vector<char> bad(soup.points.size(), 0);
  for (std::size_t i = 0; i < soup.points.size(); ++i) {
    const Vec3& p = soup.points[i];
    if (std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])) continue;
    bad[i] = 1;
    report.nan_inf_coords.add(static_cast<std::int64_t>(i));
  }
  if (report.nan_inf_coords.count == 0 || options.repair) return bad;
  const std::size_t first = static_cast<std::size_t>(report.nan_inf_coords.first[0]);
  const Vec3& p = soup.points[first];
  const bool nan = std::isnan(p[0]) || std::isnan(p[1]) || std::isnan(p[2]);
  std::string message = soup.point_location(first) + ": vertex " + std::to_string(first) +
                        " has a " + (nan ? "NaN" : "infinite") + " coordinate";
  if (report.nan_inf_coords.count > 1)
    message +=
        " (" + std::to_string(report.nan_inf_coords.count) + " vertices with NaN/Inf coordinates)";
  throw InputError(message);
}

std::uint64_t count_triangles(const PolygonSoup& soup) {
  std::uint64_t triangles = 0;
  for (std::size_t p = 0; p < soup.num_polygons(); ++p) {
    const std::size_t n = soup.begin[p + 1] - soup.begin[p];
    triangles += n >= 3 ? n - 2 : 1;
  }
  return triangles;
}

// Step 2. Checks index ranges and fan-triangulates. Polygons with fewer than 3 vertices are
// counted as zero-area faces; with repair, polygons with bad indices or NaN vertices are dropped.
std::vector<Triangle> triangulate(const PolygonSoup& soup, const std::vector<char>& bad_point,
                                  const LoadOptions& options, ValidationReport& report) {
  const std::uint64_t total = count_triangles(soup);
  if (total > options.max_faces)
    throw LimitError(soup.name + ": " + std::to_string(total) + " triangles exceed the limit of " +
                     std::to_string(options.max_faces) + " (max_faces)");
  if (soup.points.size() >= std::numeric_limits<std::uint32_t>::max())
    throw LimitError(soup.name + ": too many vertices (" + std::to_string(soup.points.size()) +
                     ")");
  report.input_triangles = total;
  const auto n = static_cast<std::int64_t>(soup.points.size());
  std::vector<Triangle> triangles;
  triangles.reserve(total);
  for (std::size_t p = 0; p < soup.num_polygons(); ++p) {
    const auto polygon = soup.polygon(p);
    // The first few corners, for the report's samples (built only when a defect is recorded).
    const auto corners = [&polygon] {
      return std::vector<std::int64_t>(polygon.begin(),
                                       polygon.begin() + std::min<std::size_t>(polygon.size(), 8));
    };
    const auto outside = std::find_if(polygon.begin(), polygon.end(),
                                      [n](std::int64_t i) { return i < 0 || i >= n; });
    if (outside != polygon.end()) {
      report.out_of_range_indices.add(p, corners());
      if (!options.repair)
        throw InputError(soup.polygon_location(p) + ": face " + std::to_string(p) +
                         " has out-of-range vertex index " + std::to_string(*outside) +
                         (*outside < 0 ? " (negative)" : "") + "; the file has " +
                         count_of(soup.points.size(), "vertex", "vertices"));
      continue;
    }
    if (std::any_of(polygon.begin(), polygon.end(), [&](std::int64_t i) { return bad_point[i]; }))
      continue;  // repair mode: faces on NaN/Inf vertices are dropped with them
    if (polygon.size() < 3) {
      report.zero_area_faces.add(p, corners());
      continue;
    }
    if (polygon.size() > 3) ++report.polygons_triangulated;
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
      triangles.push_back(
          {{static_cast<std::uint32_t>(polygon[0]), static_cast<std::uint32_t>(polygon[k]),
            static_cast<std::uint32_t>(polygon[k + 1])},
           p});
  }
  return triangles;
}

bool has_zero_area(const Triangle& t, const std::vector<Vec3>& points) {
  if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[2] == t.v[0]) return true;
  const Vec3& a = points[t.v[0]];
  const Vec3 n = OpenMesh::cross(points[t.v[1]] - a, points[t.v[2]] - a);
  return n.sqrnorm() == 0.0;  // exactly zero: collinear corners, not merely thin
}

// Step 3. Zero-area faces and faces with the same vertex set as an earlier one (in either
// orientation) are always removed: they carry no surface and would break the edge checks.
void remove_degenerate_and_duplicates(std::vector<Triangle>& triangles,
                                      const std::vector<Vec3>& points, ValidationReport& report) {
  std::erase_if(triangles, [&](const Triangle& t) {
    if (!has_zero_area(t, points)) return false;
    report.zero_area_faces.add(t.polygon, corners_of(t));
    return true;
  });
  // Sorting the vertex sets puts duplicates next to each other; the earliest face is kept.
  // (Much faster than a hash set of triples on meshes of a few 100k faces.)
  std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> keys(triangles.size());
  for (std::uint32_t i = 0; i < triangles.size(); ++i) {
    keys[i] = {triangles[i].v, i};
    std::sort(keys[i].first.begin(), keys[i].first.end());
  }
  std::sort(keys.begin(), keys.end());
  std::vector<char> duplicate(triangles.size(), 0);
  for (std::size_t i = 1; i < keys.size(); ++i)
    if (keys[i].first == keys[i - 1].first) duplicate[keys[i].second] = 1;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    if (duplicate[i])
      report.duplicate_faces.add(triangles[i].polygon, corners_of(triangles[i]));
    else
      triangles[kept++] = triangles[i];
  }
  triangles.resize(kept);
  if (report.zero_area_faces.count > 0)
    spdlog::warn("{}: removed {} zero-area faces (first: {})", report.source,
                 report.zero_area_faces.count, report.zero_area_faces.describe_first());
  if (report.duplicate_faces.count > 0)
    spdlog::warn("{}: removed {} duplicate faces (first: {})", report.source,
                 report.duplicate_faces.count, report.duplicate_faces.describe_first());
}

// How an undirected edge is used by the faces accepted so far.
struct EdgeUse {
  std::uint8_t faces = 0;
  bool low_to_high = false;  // used as halfedge min -> max
  bool high_to_low = false;
};

enum class EdgeVerdict { kOk, kNonManifold, kOrientation };

// Open-addressing table from undirected edge key to its use: several times faster than
// std::unordered_map here, which matters on large meshes (one lookup per halfedge).
class EdgeTable {
 public:
  explicit EdgeTable(std::size_t expected_edges) {
    std::size_t capacity = 16;
    while (capacity < 2 * expected_edges) capacity *= 2;
    keys_.assign(capacity, kEmpty);
    uses_.resize(capacity);
  }
  static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
    return std::uint64_t(std::min(a, b)) << 32 | std::max(a, b);
  }
  const EdgeUse* find(std::uint64_t key) const {
    const std::size_t slot = slot_of(key);
    return keys_[slot] == key ? &uses_[slot] : nullptr;
  }
  EdgeUse& operator[](std::uint64_t key) {
    if (2 * (size_ + 1) > keys_.size()) grow();  // stay at most half full
    const std::size_t slot = slot_of(key);
    if (keys_[slot] == kEmpty) ++size_;
    keys_[slot] = key;
    return uses_[slot];
  }

 private:
  // Kept triangles have distinct corners, so min << 32 | max is never all ones.
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
  std::size_t slot_of(std::uint64_t key) const {
    const std::size_t mask = keys_.size() - 1;
    std::size_t slot = (key * 0x9E3779B97F4A7C15ull >> 20) & mask;
    while (keys_[slot] != kEmpty && keys_[slot] != key) slot = (slot + 1) & mask;
    return slot;
  }
  void grow() {
    std::vector<std::uint64_t> keys(keys_.size() * 2, kEmpty);
    std::vector<EdgeUse> uses(keys.size());
    keys.swap(keys_);
    uses.swap(uses_);
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (keys[i] == kEmpty) continue;
      const std::size_t slot = slot_of(keys[i]);
      keys_[slot] = keys[i];
      uses_[slot] = uses[i];
    }
  }
  std::vector<std::uint64_t> keys_;
  std::vector<EdgeUse> uses_;
  std::size_t size_ = 0;
};

EdgeVerdict classify(const Triangle& t, const EdgeTable& edges) {
  EdgeVerdict verdict = EdgeVerdict::kOk;
  for (int k = 0; k < 3; ++k) {
    const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
    const EdgeUse* use = edges.find(EdgeTable::key(a, b));
    if (use == nullptr) continue;
    if (use->faces >= 2) return EdgeVerdict::kNonManifold;
    if (a < b ? use->low_to_high : use->high_to_low) verdict = EdgeVerdict::kOrientation;
  }
  return verdict;
}

[[noreturn]] void refuse_faces(const std::string& name, const FaceDefects& defects,
                               const std::string& what) {
  throw InputError(name + ": " + count_of(defects.count, "face", "faces") + " rejected " + what +
                   " (first: " + defects.describe_first() + ")");
}

// Step 4. Accepts faces in file order. A face is rejected if one of its edges already has two
// faces (non-manifold edge) or if one of its halfedges is already used in the same direction
// (its orientation contradicts a neighbour's). These are the faces OpenMesh's add_face refuses.
void reject_bad_edges(std::vector<Triangle>& triangles, const LoadOptions& options,
                      ValidationReport& report) {
  EdgeTable edges(triangles.size() * 3 / 2 + 3);
  std::erase_if(triangles, [&](const Triangle& t) {
    switch (classify(t, edges)) {
      case EdgeVerdict::kNonManifold:
        report.rejected_nonmanifold.add(t.polygon, corners_of(t));
        return true;
      case EdgeVerdict::kOrientation:
        report.inconsistent_orientation.add(t.polygon, corners_of(t));
        return true;
      case EdgeVerdict::kOk:
        break;
    }
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t.v[k], b = t.v[(k + 1) % 3];
      EdgeUse& use = edges[EdgeTable::key(a, b)];
      ++use.faces;
      (a < b ? use.low_to_high : use.high_to_low) = true;
    }
    return false;
  });
  if (options.repair) {
    if (report.rejected_nonmanifold.count + report.inconsistent_orientation.count > 0)
      spdlog::warn(
          "{}: dropped {} faces on non-manifold edges and {} with inconsistent orientation",
          report.source, report.rejected_nonmanifold.count, report.inconsistent_orientation.count);
    return;
  }
  if (report.rejected_nonmanifold.count > 0)
    refuse_faces(report.source, report.rejected_nonmanifold,
                 "as non-manifold (an edge with more than two faces)");
  if (report.inconsistent_orientation.count > 0)
    refuse_faces(report.source, report.inconsistent_orientation,
                 "for inconsistent orientation (flipped relative to a neighbour)");
}

// Faces around each vertex, as (triangle, corner) pairs in compressed-row form.
struct VertexFaces {
  std::vector<std::size_t> offset;
  std::vector<std::pair<std::uint32_t, std::uint8_t>> entries;
};

VertexFaces vertex_faces(const std::vector<Triangle>& triangles, std::size_t num_points) {
  VertexFaces vf;
  vf.offset.assign(num_points + 1, 0);
  for (const Triangle& t : triangles)
    for (std::uint32_t v : t.v) ++vf.offset[v + 1];
  std::partial_sum(vf.offset.begin(), vf.offset.end(), vf.offset.begin());
  vf.entries.resize(triangles.size() * 3);
  std::vector<std::size_t> fill(vf.offset.begin(), vf.offset.end() - 1);
  for (std::uint32_t t = 0; t < triangles.size(); ++t)
    for (std::uint8_t k = 0; k < 3; ++k) vf.entries[fill[triangles[t].v[k]]++] = {t, k};
  return vf;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

// Groups the faces around one vertex into fans: faces sharing an edge at the vertex are in the
// same fan. Returns the fan (root) of each face; `parent` and `links` are scratch buffers.
void group_fans(const std::vector<Triangle>& triangles,
                std::span<const std::pair<std::uint32_t, std::uint8_t>> around,
                std::vector<std::uint32_t>& parent,
                std::vector<std::pair<std::uint32_t, std::uint32_t>>& links) {
  parent.resize(around.size());
  std::iota(parent.begin(), parent.end(), 0u);
  links.clear();
  for (std::uint32_t e = 0; e < around.size(); ++e) {
    const auto& [t, k] = around[e];
    links.push_back({triangles[t].v[(k + 1) % 3], e});
    links.push_back({triangles[t].v[(k + 2) % 3], e});
  }
  std::sort(links.begin(), links.end());
  for (std::size_t i = 1; i < links.size(); ++i)
    if (links[i].first == links[i - 1].first)
      parent[find_root(parent, links[i].second)] = find_root(parent, links[i - 1].second);
  for (std::uint32_t e = 0; e < around.size(); ++e) parent[e] = find_root(parent, e);
}

// Step 5. A vertex whose faces form more than one fan (a "bowtie") is non-manifold. Repair gives
// every fan but the first its own copy of the vertex, which is what makes the surface manifold
// without moving any geometry.
void split_nonmanifold_vertices(std::vector<Triangle>& triangles, std::vector<Vec3>& points,
                                const PolygonSoup& soup, const LoadOptions& options,
                                ValidationReport& report) {
  const std::size_t n = points.size();
  const VertexFaces vf = vertex_faces(triangles, n);
  std::vector<std::uint32_t> parent;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> links;
  for (std::size_t v = 0; v < n; ++v) {
    const std::span around(vf.entries.data() + vf.offset[v], vf.offset[v + 1] - vf.offset[v]);
    if (around.size() < 2) continue;
    group_fans(triangles, around, parent, links);
    if (std::all_of(parent.begin(), parent.end(), [&](std::uint32_t r) { return r == parent[0]; }))
      continue;
    report.nonmanifold_vertices.add(static_cast<std::int64_t>(v));
    if (!options.repair) continue;
    std::unordered_map<std::uint32_t, std::uint32_t> copy_of_fan{{parent[0], std::uint32_t(v)}};
    for (std::uint32_t e = 0; e < around.size(); ++e) {
      auto [it, inserted] = copy_of_fan.try_emplace(parent[e], std::uint32_t(points.size()));
      if (inserted) {
        points.push_back(points[v]);
        ++report.split_vertices;
      }
      triangles[around[e].first].v[around[e].second] = it->second;
    }
  }
  if (report.nonmanifold_vertices.count == 0) return;
  const auto first = static_cast<std::size_t>(report.nonmanifold_vertices.first[0]);
  if (!options.repair)
    throw InputError(soup.point_location(first) + ": " +
                     count_of(report.nonmanifold_vertices.count, "non-manifold vertex",
                              "non-manifold vertices") +
                     " (first: vertex " + std::to_string(first) +
                     ", where separate fans of faces meet)");
  spdlog::warn("{}: split {} non-manifold vertices into {} extra copies", report.source,
               report.nonmanifold_vertices.count, report.split_vertices);
}

// Step 6. Adds the used vertices (in index order, so the mesh keeps the file's vertex order) and
// the faces. After the previous steps add_face cannot fail; if it does, the face is counted as
// rejected rather than silently lost.
Mesh build_openmesh(const std::vector<Triangle>& triangles, const std::vector<Vec3>& points,
                    std::size_t input_points, const LoadOptions& options,
                    ValidationReport& report) {
  std::vector<VertexHandle> handle(points.size());
  std::vector<char> used(points.size(), 0);
  for (const Triangle& t : triangles)
    for (std::uint32_t v : t.v) used[v] = 1;
  report.isolated_vertices =
      input_points - std::count(used.begin(), used.begin() + input_points, 1);
  if (report.isolated_vertices > 0)
    spdlog::info("{}: {} isolated vertices (used by no face) were not added", report.source,
                 report.isolated_vertices);
  Mesh mesh;
  mesh.reserve(std::count(used.begin(), used.end(), 1), triangles.size() * 3 / 2 + 3,
               triangles.size());
  for (std::size_t v = 0; v < points.size(); ++v)
    if (used[v]) handle[v] = mesh.add_vertex(points[v]);
  for (const Triangle& t : triangles) {
    if (mesh.add_face(handle[t.v[0]], handle[t.v[1]], handle[t.v[2]]).is_valid()) continue;
    report.rejected_nonmanifold.add(t.polygon, corners_of(t));
    if (!options.repair)
      refuse_faces(report.source, report.rejected_nonmanifold, "as non-manifold by OpenMesh");
  }
  return mesh;
}

}  // namespace

std::string FaceDefects::describe_first() const {
  if (first.empty()) return "none";
  std::string out = "face " + std::to_string(first[0].face) + ", vertices";
  for (std::int64_t v : first[0].vertices) {
    // Appended piece by piece: GCC 12 warns (-Wrestrict, a false positive of its inlined
    // std::string code) on `out += " " + std::to_string(v)`.
    out += ' ';
    out += std::to_string(v);
  }
  return out;
}

LoadedMesh build_mesh(const PolygonSoup& soup, const LoadOptions& options) {
  LoadedMesh result;
  ValidationReport& report = result.report;
  report.source = soup.name;
  report.format = soup.format;
  report.repair = options.repair;
  report.input_vertices = soup.points.size();
  report.input_polygons = soup.num_polygons();
  if (soup.num_polygons() == 0) throw InputError(soup.name + ": no faces in file");

  const std::vector<char> bad_point = check_coordinates(soup, options, report);
  std::vector<Triangle> triangles = triangulate(soup, bad_point, options, report);
  remove_degenerate_and_duplicates(triangles, soup.points, report);
  reject_bad_edges(triangles, options, report);
  std::vector<Vec3> points = soup.points;
  split_nonmanifold_vertices(triangles, points, soup, options, report);
  result.mesh = build_openmesh(triangles, points, soup.points.size(), options, report);
  if (result.mesh.n_faces() == 0)
    throw InputError(soup.name + ": no valid faces (all " + std::to_string(report.input_triangles) +
                     " were degenerate or dropped)");
  report.dropped_faces = report.input_triangles - result.mesh.n_faces();
  measure_topology(result.mesh, report);
  return result;
}

namespace {

std::size_t count_components(const Mesh& mesh) {
  std::vector<char> seen(mesh.n_faces(), 0);
  std::size_t components = 0;
  std::vector<FaceHandle> stack;
  for (auto start : mesh.faces()) {
    if (seen[start.idx()]) continue;
    ++components;
    seen[start.idx()] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const FaceHandle f = stack.back();
      stack.pop_back();
      for (auto g : mesh.ff_range(f))
        if (!mesh.status(g).deleted() && !seen[g.idx()]) {
          seen[g.idx()] = 1;
          stack.push_back(g);
        }
    }
  }
  return components;
}

std::size_t count_boundary_loops(const Mesh& mesh) {
  std::vector<char> seen(mesh.n_halfedges(), 0);
  std::size_t loops = 0;
  for (auto start : mesh.halfedges()) {
    if (!mesh.is_boundary(start) || seen[start.idx()]) continue;
    ++loops;
    // Bounded walk: a corrupt next-pointer cycle must not hang the report.
    HalfedgeHandle h = start;
    for (std::size_t steps = 0; steps < mesh.n_halfedges() && !seen[h.idx()]; ++steps) {
      seen[h.idx()] = 1;
      h = mesh.next_halfedge_handle(h);
    }
  }
  return loops;
}

}  // namespace

void measure_topology(const Mesh& mesh, ValidationReport& report) {
  report.vertices = report.faces = report.edges = 0;
  for (auto v : mesh.vertices()) (void)v, ++report.vertices;
  for (auto e : mesh.edges()) (void)e, ++report.edges;
  for (auto f : mesh.faces()) (void)f, ++report.faces;
  report.components = count_components(mesh);
  report.boundary_loops = count_boundary_loops(mesh);
  report.euler = static_cast<std::int64_t>(report.vertices) -
                 static_cast<std::int64_t>(report.edges) + static_cast<std::int64_t>(report.faces);
  report.genus = (2 * static_cast<std::int64_t>(report.components) -
                  static_cast<std::int64_t>(report.boundary_loops) - report.euler) /
                 2;
  bool first = true;
  for (auto v : mesh.vertices()) {
    const Vec3& p = mesh.point(v);
    report.bbox_min = first ? p : report.bbox_min.minimize(p);
    report.bbox_max = first ? p : report.bbox_max.maximize(p);
    first = false;
  }
  report.diagonal = (report.bbox_max - report.bbox_min).norm();
}

namespace {

nlohmann::json to_json(const FaceDefects& d) {
  nlohmann::json first = nlohmann::json::array();
  for (const auto& s : d.first) first.push_back({{"face", s.face}, {"vertices", s.vertices}});
  return {{"count", d.count}, {"first", first}};
}

nlohmann::json to_json(const VertexDefects& d) { return {{"count", d.count}, {"first", d.first}}; }

}  // namespace

nlohmann::json ValidationReport::to_json() const {
  using dynremesh::to_json;
  return {
      {"source", source},
      {"format", format},
      {"repair", repair},
      {"input",
       {{"vertices", input_vertices},
        {"polygons", input_polygons},
        {"triangles", input_triangles}}},
      {"vertices", vertices},
      {"faces", faces},
      {"edges", edges},
      {"components", components},
      {"boundary_loops", boundary_loops},
      {"euler", euler},
      {"genus", genus},
      {"bbox",
       {{"min", {bbox_min[0], bbox_min[1], bbox_min[2]}},
        {"max", {bbox_max[0], bbox_max[1], bbox_max[2]}}}},
      {"diagonal", diagonal},
      {"defects",
       {{"nan_inf_coords", dynremesh::to_json(nan_inf_coords)},
        {"out_of_range_indices", dynremesh::to_json(out_of_range_indices)},
        {"rejected_nonmanifold", dynremesh::to_json(rejected_nonmanifold)},
        {"inconsistent_orientation", dynremesh::to_json(inconsistent_orientation)},
        {"nonmanifold_vertices", dynremesh::to_json(nonmanifold_vertices)},
        {"zero_area_faces", dynremesh::to_json(zero_area_faces)},
        {"duplicate_faces", dynremesh::to_json(duplicate_faces)},
        {"isolated_vertices", isolated_vertices},
        {"isolated_vertices_policy", "not added to the mesh"},
        {"polygons_triangulated", polygons_triangulated},
        {"dropped_faces", dropped_faces},
        {"split_vertices", split_vertices}}},
  };
}

std::string ValidationReport::summary() const {
  std::ostringstream s;
  s.precision(17);
  s << source << " (" << format << (repair ? ", repaired" : "") << ")\n"
    << "  vertices " << vertices << ", faces " << faces << ", edges " << edges << "\n"
    << "  components " << components << ", boundary loops " << boundary_loops << ", euler " << euler
    << ", genus " << genus << "\n"
    << "  bbox [" << bbox_min[0] << ", " << bbox_min[1] << ", " << bbox_min[2] << "] - ["
    << bbox_max[0] << ", " << bbox_max[1] << ", " << bbox_max[2] << "], diagonal " << diagonal
    << "\n"
    << "  input: " << input_vertices << " vertices, " << input_polygons << " polygons ("
    << polygons_triangulated << " triangulated), " << input_triangles << " triangles\n";
  const auto line = [&s](const char* what, std::size_t count, const std::string& first) {
    if (count == 0) return;
    s << "  " << what << ": " << count << (first.empty() ? "" : " (first: " + first + ")") << "\n";
  };
  const auto first_vertex = [](const VertexDefects& d) {
    return d.first.empty() ? std::string() : "vertex " + std::to_string(d.first[0]);
  };
  line("NaN/Inf vertices", nan_inf_coords.count, first_vertex(nan_inf_coords));
  line("faces with out-of-range indices", out_of_range_indices.count,
       out_of_range_indices.describe_first());
  line("faces rejected as non-manifold", rejected_nonmanifold.count,
       rejected_nonmanifold.describe_first());
  line("faces with inconsistent orientation", inconsistent_orientation.count,
       inconsistent_orientation.describe_first());
  line("non-manifold vertices", nonmanifold_vertices.count, first_vertex(nonmanifold_vertices));
  line("zero-area faces removed", zero_area_faces.count, zero_area_faces.describe_first());
  line("duplicate faces removed", duplicate_faces.count, duplicate_faces.describe_first());
  line("isolated vertices (not added)", isolated_vertices, "");
  line("vertex copies from splitting", split_vertices, "");
  line("faces dropped in total", dropped_faces, "");
  return s.str();
}

}  // namespace dynremesh
