#pragma once
// The skeleton sidecar file: a user's selection of feature edges and corners of D, or what
// `dynremesh features` detected. JSON, D vertex indices (0-based, in the order of the mesh file):
//
//   {"format": "dynremesh-skeleton", "version": 1, "vertices": 8,
//    "bone_edges": [[0, 1], [1, 2]], "corners": [0]}
//
// "vertices" (optional on reading) is D's vertex count, checked against the mesh so that a file
// made for another mesh is refused.
#include <string>

#include "core/domain_skeleton.h"

namespace dynremesh {

// Throws InputError naming the file and the problem (unreadable, not JSON, a missing or malformed
// field with its index, a vertex count that does not match).
SkeletonSpec read_skeleton_file(const std::string& path, std::size_t num_vertices);
SkeletonSpec parse_skeleton_json(const std::string& text, const std::string& where,
                                 std::size_t num_vertices);
std::string skeleton_json(const SkeletonSpec& spec, std::size_t num_vertices);
void write_skeleton_file(const std::string& path, const SkeletonSpec& spec,
                         std::size_t num_vertices);

}  // namespace dynremesh
