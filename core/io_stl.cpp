// STL, ascii ("solid ... facet ... vertex x y z ... endsolid") and binary (80-byte header,
// uint32 triangle count, 50 bytes per triangle). STL stores every triangle's corners separately;
// corners with identical coordinates are welded into one vertex so that the mesh is connected.
#include <bit>
#include <cstring>
#include <string>
#include <unordered_map>

#include "core/io.h"
#include "core/polygon_soup.h"

namespace dynremesh {
namespace {

constexpr std::size_t kBinaryHeaderBytes = 84;
constexpr std::size_t kBinaryTriangleBytes = 50;

struct PointHash {
  std::size_t operator()(const Vec3& p) const {
    std::size_t h = 0;
    for (int k = 0; k < 3; ++k) h = h * 0x9E3779B97F4A7C15ull + std::hash<double>{}(p[k]);
    return h;
  }
};

// Maps coordinates to vertex indices; equal coordinates (== on doubles) share one vertex.
class VertexWelder {
 public:
  explicit VertexWelder(PolygonSoup& soup) : soup_(soup) {}
  std::int64_t index_of(Vec3 p, std::uint32_t line) {
    for (int k = 0; k < 3; ++k) p[k] += 0.0;  // -0.0 becomes +0.0, so both hash alike
    const auto [it, inserted] =
        index_.try_emplace(p, static_cast<std::int64_t>(soup_.points.size()));
    if (inserted) soup_.add_point(p, line);
    return it->second;
  }

 private:
  PolygonSoup& soup_;
  std::unordered_map<Vec3, std::int64_t, PointHash> index_;
};

float read_float_le(const char* raw) {
  unsigned char bytes[4];
  std::memcpy(bytes, raw, 4);
  if constexpr (std::endian::native == std::endian::big)
    std::swap(bytes[0], bytes[3]), std::swap(bytes[1], bytes[2]);
  float value;
  std::memcpy(&value, bytes, 4);
  return value;
}

std::uint32_t read_uint32_le(const char* raw) {
  const auto* b = reinterpret_cast<const unsigned char*>(raw);
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 |
         std::uint32_t(b[3]) << 24;
}

bool looks_like_binary(std::string_view bytes) {
  if (bytes.size() < kBinaryHeaderBytes) return false;
  const std::uint64_t count = read_uint32_le(bytes.data() + 80);
  // Exporters also start binary headers with "solid", so the size decides first.
  if (kBinaryHeaderBytes + count * kBinaryTriangleBytes == bytes.size()) return true;
  std::string_view probe = bytes;
  if (parse::next_token(probe) != "solid") return true;
  // An ascii file has no NUL bytes; a binary one whose header happens to say "solid" (and whose
  // size is off, e.g. truncated) almost always has some among its first floats.
  return bytes.substr(0, 1024).find('\0') != std::string_view::npos;
}

PolygonSoup parse_binary_stl(std::string_view bytes, const std::string& name,
                             std::size_t max_faces) {
  const std::uint64_t count = read_uint32_le(bytes.data() + 80);
  parse::check_face_limit(count, max_faces, name);
  const std::uint64_t room = (bytes.size() - kBinaryHeaderBytes) / kBinaryTriangleBytes;
  if (count > room)
    parse::fail(name, 0,
                "truncated binary STL: header declares " + std::to_string(count) +
                    " triangles, but the file holds only " + std::to_string(room));
  PolygonSoup soup;
  soup.corners.reserve(count * 3);
  soup.begin.reserve(count + 1);
  VertexWelder welder(soup);
  for (std::uint64_t t = 0; t < count; ++t) {
    // Skip the 12-byte facet normal; it is recomputed from the corners.
    const char* record = bytes.data() + kBinaryHeaderBytes + t * kBinaryTriangleBytes + 12;
    for (int c = 0; c < 3; ++c) {
      const char* raw = record + 12 * c;
      const Vec3 p(read_float_le(raw), read_float_le(raw + 4), read_float_le(raw + 8));
      soup.corners.push_back(welder.index_of(p, 0));
    }
    soup.close_polygon();
  }
  return soup;
}

PolygonSoup parse_ascii_stl(std::string_view bytes, const std::string& name,
                            std::size_t max_faces) {
  PolygonSoup soup;
  VertexWelder welder(soup);
  parse::LineReader reader(bytes);
  std::string_view line;
  std::uint32_t loop_line = 0;
  bool in_loop = false;
  while (reader.next(line)) {
    std::string_view rest = line;
    const std::string_view keyword = parse::next_token(rest);
    const std::uint32_t n = reader.line_number();
    if (keyword == "outer") {
      in_loop = true;
      loop_line = n;
    } else if (keyword == "vertex") {
      if (!in_loop) parse::fail(name, n, "STL vertex outside of an outer loop");
      Vec3 p;
      for (int k = 0; k < 3; ++k) {
        const std::string_view token = parse::next_token(rest);
        if (!parse::to_double(token, p[k]))
          parse::fail(name, n, "vertex coordinate " + parse::quote(token) + " is not a number");
      }
      soup.corners.push_back(welder.index_of(p, n));
    } else if (keyword == "endloop") {
      if (!in_loop) parse::fail(name, n, "STL endloop without an outer loop");
      in_loop = false;
      soup.close_polygon(loop_line);
      parse::check_face_limit(soup.num_polygons(), max_faces, name);
    } else if (keyword != "solid" && keyword != "facet" && keyword != "endfacet" &&
               keyword != "endsolid" && !keyword.empty()) {
      parse::fail(name, n, "unexpected STL keyword " + parse::quote(keyword));
    }
  }
  if (in_loop) parse::fail(name, reader.line_number(), "truncated STL: unterminated outer loop");
  return soup;
}

}  // namespace

PolygonSoup parse_stl(std::string_view bytes, const std::string& name, std::size_t max_faces) {
  if (bytes.empty()) parse::fail(name, 0, "empty file");
  return looks_like_binary(bytes) ? parse_binary_stl(bytes, name, max_faces)
                                  : parse_ascii_stl(bytes, name, max_faces);
}

}  // namespace dynremesh
