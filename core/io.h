#pragma once
// Reading and writing meshes. Formats: OBJ, OFF, PLY (ascii and binary), STL (read only).
// Reading goes file -> PolygonSoup (own parsers, polygon_soup.h) -> validated Mesh (validation.h).
// Writing is deterministic (same mesh, same bytes) and lossless for doubles.
#include <string>
#include <string_view>
#include <vector>

#include "core/mesh.h"
#include "core/validation.h"

namespace dynremesh {

// Format by extension (.obj .off .ply .stl, case-insensitive). Throws InputError / LimitError.
LoadedMesh load_mesh(const std::string& path, const LoadOptions& options = {});
LoadedMesh load_mesh_from_memory(std::string_view bytes, const std::string& format,
                                 const std::string& name_for_messages,
                                 const LoadOptions& options = {});

struct WriteOptions {
  bool binary = false;  // binary_little_endian PLY; only meaningful for .ply
};

// Format by extension: .obj .off .ply. Deleted elements are skipped and the rest renumbered
// compactly. Throws InputError for an unknown extension or an unwritable path.
void write_mesh(const Mesh& mesh, const std::string& path);
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options);
std::string write_mesh_to_memory(const Mesh& mesh, const std::string& format,
                                 const WriteOptions& options = {});

// Lower-case extension without the dot ("" if none).
std::string format_from_path(const std::string& path);

// Per-format writers (io_obj.cpp, io_off.cpp, io_ply.cpp).
std::string write_obj(const Mesh& mesh);
std::string write_off(const Mesh& mesh);
std::string write_ply(const Mesh& mesh, bool binary);

namespace detail {
// Shortest decimal text that reads back to exactly `value`.
void append_double(std::string& out, double value);
// Compact 0-based indices of non-deleted vertices (deleted ones map to -1).
std::vector<int> compact_vertex_indices(const Mesh& mesh, std::size_t& count);
std::size_t count_live_faces(const Mesh& mesh);
}  // namespace detail

}  // namespace dynremesh
