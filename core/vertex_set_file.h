#pragma once
// Index sets of a mesh's elements: vertex sets for `dynremesh edit` (the region of influence and
// the handle), face sets for `dynremesh remesh --region-faces` (a region of D, thesis 4.1). Either
// text, one index per line ('#' starts a comment, blank lines are skipped), or JSON, a plain
// array `[3, 4, 5]` or an object `{"indices": [3, 4, 5]}`. Indices are 0-based in the loaded
// mesh's vertex or face order. Every error names the file and the line (text) or the array entry
// (JSON).
#include <cstddef>
#include <string>
#include <vector>

namespace dynremesh {

struct IndexSet {
  std::vector<int> indices;
  std::vector<std::string> where;  // per index: "file:line" or "file: indices[k]"
};
using VertexSet = IndexSet;

VertexSet parse_vertex_set(const std::string& text, const std::string& name,
                           std::size_t num_vertices);
VertexSet read_vertex_set(const std::string& path, std::size_t num_vertices);

// The same for face indices (`indices` are face indices; errors say "face").
IndexSet parse_face_set(const std::string& text, const std::string& name, std::size_t num_faces);
IndexSet read_face_set(const std::string& path, std::size_t num_faces);

}  // namespace dynremesh
