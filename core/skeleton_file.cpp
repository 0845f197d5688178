#include "core/skeleton_file.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

namespace {
[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw InputError(where + ": " + what);
}

int vertex_index(const nlohmann::json& j, const std::string& where, const std::string& field,
                 std::size_t num_vertices) {
  if (!j.is_number_integer()) fail(where, field + " is not an integer vertex index");
  const long long v = j.get<long long>();
  if (v < 0 || static_cast<std::size_t>(v) >= num_vertices)
    fail(where, field + " = " + std::to_string(v) + " is out of range (the mesh has " +
                    std::to_string(num_vertices) + " vertices)");
  return static_cast<int>(v);
}
}  // namespace

SkeletonSpec parse_skeleton_json(const std::string& text, const std::string& where,
                                 std::size_t num_vertices) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    fail(where, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) fail(where, "the skeleton must be a JSON object");
  if (j.contains("vertices") && (!j["vertices"].is_number_integer() ||
                                 j["vertices"].get<long long>() != (long long)num_vertices))
    fail(where, "made for a mesh with " + j["vertices"].dump() + " vertices, this one has " +
                    std::to_string(num_vertices));
  SkeletonSpec spec;
  if (j.contains("bone_edges")) {
    const auto& edges = j["bone_edges"];
    if (!edges.is_array()) fail(where, "bone_edges must be an array of vertex pairs");
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const std::string field = "bone_edges[" + std::to_string(i) + "]";
      if (!edges[i].is_array() || edges[i].size() != 2) fail(where, field + " is not a pair");
      spec.bone_edges.emplace_back(vertex_index(edges[i][0], where, field, num_vertices),
                                   vertex_index(edges[i][1], where, field, num_vertices));
    }
  }
  if (j.contains("corners")) {
    const auto& corners = j["corners"];
    if (!corners.is_array()) fail(where, "corners must be an array of vertex indices");
    for (std::size_t i = 0; i < corners.size(); ++i)
      spec.corners.push_back(
          vertex_index(corners[i], where, "corners[" + std::to_string(i) + "]", num_vertices));
  }
  return spec;
}

SkeletonSpec read_skeleton_file(const std::string& path, std::size_t num_vertices) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the skeleton file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_skeleton_json(text.str(), path, num_vertices);
}

std::string skeleton_json(const SkeletonSpec& spec, std::size_t num_vertices) {
  nlohmann::json edges = nlohmann::json::array();
  for (const auto& [a, b] : spec.bone_edges) edges.push_back({a, b});
  nlohmann::json j = {{"format", "dynremesh-skeleton"},
                      {"version", 1},
                      {"vertices", num_vertices},
                      {"bone_edges", edges},
                      {"corners", spec.corners}};
  return j.dump() + "\n";
}

void write_skeleton_file(const std::string& path, const SkeletonSpec& spec,
                         std::size_t num_vertices) {
  std::ofstream out(path, std::ios::binary);
  if (!out) fail(path, "cannot write the skeleton file");
  out << skeleton_json(spec, num_vertices);
  if (!out) fail(path, "writing the skeleton file failed");
}

}  // namespace dynremesh
