#include "core/vertex_set_file.h"

#include <cctype>
#include <charconv>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/errors.h"

namespace dynremesh {

namespace {

// The element the indices number: "vertex" or "face".
struct Element {
  const char* one;
  const char* many;
};
constexpr Element kVertex{"vertex", "vertices"}, kFace{"face", "faces"};

void add_index(IndexSet& set, long long v, const std::string& where, std::size_t n,
               const Element& e) {
  if (v < 0 || static_cast<std::size_t>(v) >= n)
    throw InputError(where + ": " + e.one + " " + std::to_string(v) +
                     " is out of range (the mesh has " + std::to_string(n) + " " + e.many + ")");
  set.indices.push_back(static_cast<int>(v));
  set.where.push_back(where);
}

IndexSet parse_json(const std::string& text, const std::string& name, std::size_t n,
                    const Element& e) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(name + ": not valid JSON (" + e.what() + ")");
  }
  if (j.is_object()) {
    if (!j.contains("indices")) throw InputError(name + ": the JSON object has no \"indices\"");
    j = j["indices"];
  }
  if (!j.is_array()) throw InputError(name + ": expected an array of " + e.one + " indices");
  IndexSet set;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string where = name + ": indices[" + std::to_string(k) + "]";
    if (!j[k].is_number_integer())
      throw InputError(where + " is not an integer " + e.one + " index");
    add_index(set, j[k].get<long long>(), where, n, e);
  }
  return set;
}

IndexSet parse_text(const std::string& text, const std::string& name, std::size_t n,
                    const Element& element) {
  IndexSet set;
  std::istringstream in(text);
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    std::size_t b = 0, e = line.size();
    while (b < e && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(line[e - 1]))) --e;
    if (b == e) continue;
    const std::string where = name + ":" + std::to_string(number);
    long long v = 0;
    const auto [end, ec] = std::from_chars(line.data() + b, line.data() + e, v);
    if (ec != std::errc() || end != line.data() + e)
      throw InputError(where + ": '" + line.substr(b, e - b) + "' is not a " + element.one +
                       " index");
    add_index(set, v, where, n, element);
  }
  return set;
}

IndexSet parse_index_set(const std::string& text, const std::string& name, std::size_t n,
                         const Element& e) {
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  const bool json = first < text.size() && (text[first] == '[' || text[first] == '{');
  IndexSet set = json ? parse_json(text, name, n, e) : parse_text(text, name, n, e);
  if (set.indices.empty()) throw InputError(name + ": no " + e.one + " indices");
  return set;
}

IndexSet read_index_set(const std::string& path, std::size_t n, const Element& e) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + e.one + " set file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_index_set(text.str(), path, n, e);
}

}  // namespace

VertexSet parse_vertex_set(const std::string& text, const std::string& name,
                           std::size_t num_vertices) {
  return parse_index_set(text, name, num_vertices, kVertex);
}

VertexSet read_vertex_set(const std::string& path, std::size_t num_vertices) {
  return read_index_set(path, num_vertices, kVertex);
}

IndexSet parse_face_set(const std::string& text, const std::string& name, std::size_t num_faces) {
  return parse_index_set(text, name, num_faces, kFace);
}

IndexSet read_face_set(const std::string& path, std::size_t num_faces) {
  return read_index_set(path, num_faces, kFace);
}

}  // namespace dynremesh
