// Format dispatch for reading and writing, and the helpers the writers share.
#include "core/io.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <fstream>

#include "core/errors.h"

namespace dynremesh {

std::string format_from_path(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

namespace {

PolygonSoup parse_soup(std::string_view bytes, const std::string& format, const std::string& name,
                       std::size_t max_faces) {
  if (format == "obj") return parse_obj(bytes, name, max_faces);
  if (format == "off") return parse_off(bytes, name, max_faces);
  if (format == "ply") return parse_ply(bytes, name, max_faces);
  if (format == "stl") return parse_stl(bytes, name, max_faces);
  throw InputError(name + ": unknown mesh format '" + format + "' (expected obj, off, ply or stl)");
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ": cannot open file (missing or not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  // One allocation of the right size: meshes can be large, and the bytes are parsed in place.
  std::string bytes(std::filesystem::file_size(path, ec), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(in.gcount()));
  if (in.bad()) throw InputError(path + ": read error");
  return bytes;
}

}  // namespace

LoadedMesh load_mesh_from_memory(std::string_view bytes, const std::string& format,
                                 const std::string& name_for_messages, const LoadOptions& options) {
  PolygonSoup soup = parse_soup(bytes, format, name_for_messages, options.max_faces);
  soup.name = name_for_messages;
  soup.format = format;
  return build_mesh(soup, options);
}

LoadedMesh load_mesh(const std::string& path, const LoadOptions& options) {
  const std::string format = format_from_path(path);
  if (format != "obj" && format != "off" && format != "ply" && format != "stl")
    throw InputError(path + ": unknown mesh file extension (expected .obj, .off, .ply or .stl)");
  const std::string bytes = read_file(path);
  return load_mesh_from_memory(bytes, format, path, options);
}

std::string write_mesh_to_memory(const Mesh& mesh, const std::string& format,
                                 const WriteOptions& options) {
  if (options.binary && format != "ply")
    throw InputError("binary output is only supported for .ply, not ." + format);
  if (format == "obj") return write_obj(mesh);
  if (format == "off") return write_off(mesh);
  if (format == "ply") return write_ply(mesh, options.binary);
  throw InputError("cannot write mesh format '" + format + "' (expected obj, off or ply)");
}

void write_mesh(const Mesh& mesh, const std::string& path) { write_mesh(mesh, path, {}); }

void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options) {
  const std::string format = format_from_path(path);
  if (format != "obj" && format != "off" && format != "ply")
    throw InputError(path + ": unknown output extension (expected .obj, .off or .ply)");
  const std::string bytes = write_mesh_to_memory(mesh, format, options);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw InputError(path + ": cannot open file for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw InputError(path + ": write error");
}

namespace detail {

void append_double(std::string& out, double value) {
  char buffer[32];
  // std::to_chars without a precision gives the shortest round-trip representation.
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, ec == std::errc() ? end : buffer);
}

std::vector<int> compact_vertex_indices(const Mesh& mesh, std::size_t& count) {
  std::vector<int> index(mesh.n_vertices(), -1);
  count = 0;
  for (auto v : mesh.all_vertices())
    if (!mesh.status(v).deleted()) index[v.idx()] = static_cast<int>(count++);
  return index;
}

std::size_t count_live_faces(const Mesh& mesh) {
  std::size_t count = 0;
  for (auto f : mesh.all_faces())
    if (!mesh.status(f).deleted()) ++count;
  return count;
}

}  // namespace detail
}  // namespace dynremesh
