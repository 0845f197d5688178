// Stanford PLY: ascii, binary_little_endian and binary_big_endian. The vertex element's x, y, z
// (any scalar type) and the face element's vertex_indices / vertex_index list are read; every
// other property and element is skipped (which, for binary lists, still means reading them).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <string>

#include "core/io.h"
#include "core/polygon_soup.h"

namespace dynremesh {
namespace {

enum class PlyEncoding { kAscii, kLittleEndian, kBigEndian };
enum class PlyType { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool is_list = false;
  PlyType count_type = PlyType::kUInt8;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  PlyEncoding encoding = PlyEncoding::kAscii;
  std::vector<PlyElement> elements;
  std::size_t body_offset = 0;
  std::uint32_t body_line = 0;  // line number of the last header line
};

bool parse_ply_type(std::string_view s, PlyType& type) {
  static const std::pair<std::string_view, PlyType> kTypes[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUInt8},
      {"uint8", PlyType::kUInt8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUInt16},  {"uint16", PlyType::kUInt16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUInt32},     {"uint32", PlyType::kUInt32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [n, t] : kTypes)
    if (s == n) {
      type = t;
      return true;
    }
  return false;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUInt8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUInt16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUInt32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

PlyProperty parse_property_line(std::string_view rest, const std::string& name,
                                std::uint32_t line) {
  PlyProperty property;
  std::string_view type = parse::next_token(rest);
  if (type == "list") {
    property.is_list = true;
    const std::string_view count_type = parse::next_token(rest);
    if (!parse_ply_type(count_type, property.count_type) ||
        property.count_type == PlyType::kFloat32 || property.count_type == PlyType::kFloat64)
      parse::fail(name, line, "bad PLY list count type " + parse::quote(count_type));
    type = parse::next_token(rest);
  }
  if (!parse_ply_type(type, property.type))
    parse::fail(name, line, "unknown PLY property type " + parse::quote(type));
  property.name = std::string(parse::next_token(rest));
  if (property.name.empty()) parse::fail(name, line, "PLY property without a name");
  return property;
}

PlyEncoding parse_format_line(std::string_view rest, const std::string& name, std::uint32_t line) {
  const std::string_view format = parse::next_token(rest);
  if (format == "ascii") return PlyEncoding::kAscii;
  if (format == "binary_little_endian") return PlyEncoding::kLittleEndian;
  if (format == "binary_big_endian") return PlyEncoding::kBigEndian;
  parse::fail(name, line, "unknown PLY format " + parse::quote(format));
}

PlyHeader read_ply_header(std::string_view bytes, const std::string& name) {
  parse::LineReader reader(bytes);
  std::string_view line;
  if (!reader.next(line) || line != "ply") parse::fail(name, 1, "not a PLY file (no 'ply' magic)");
  PlyHeader header;
  bool has_format = false;
  while (reader.next(line)) {
    const std::uint32_t n = reader.line_number();
    std::string_view rest = line;
    const std::string_view keyword = parse::next_token(rest);
    if (keyword == "format") {
      header.encoding = parse_format_line(rest, name, n);
      has_format = true;
    } else if (keyword == "element") {
      PlyElement element;
      element.name = std::string(parse::next_token(rest));
      std::int64_t count = 0;
      const std::string_view count_token = parse::next_token(rest);
      if (!parse::to_int(count_token, count) || count < 0)
        parse::fail(name, n, "bad PLY element count " + parse::quote(count_token));
      element.count = static_cast<std::uint64_t>(count);
      header.elements.push_back(std::move(element));
    } else if (keyword == "property") {
      if (header.elements.empty()) parse::fail(name, n, "PLY property before any element");
      header.elements.back().properties.push_back(parse_property_line(rest, name, n));
    } else if (keyword == "end_header") {
      if (!has_format) parse::fail(name, n, "PLY header has no format line");
      header.body_offset = reader.position();
      header.body_line = n;
      return header;
    } else if (keyword != "comment" && keyword != "obj_info" && !keyword.empty()) {
      parse::fail(name, n, "unknown PLY header line " + parse::quote(keyword));
    }
  }
  parse::fail(name, reader.line_number(), "truncated PLY header (no end_header)");
}

// Reads scalars from a PLY body: binary with bounds checks, or ascii tokens with line numbers.
class PlyBodyReader {
 public:
  PlyBodyReader(std::string_view body, PlyEncoding encoding, const std::string& name,
                std::uint32_t first_line)
      : body_(body), encoding_(encoding), name_(name), line_(first_line + 1) {}

  double read(PlyType type, const char* what) {
    return encoding_ == PlyEncoding::kAscii ? read_ascii(what) : read_binary(type, what);
  }
  // Line of the next ascii token (0 for binary bodies).
  std::uint32_t line() {
    if (encoding_ != PlyEncoding::kAscii) return 0;
    skip_space();
    return line_;
  }
  std::size_t remaining() const { return body_.size() - pos_; }

 private:
  double read_binary(PlyType type, const char* what) {
    const std::size_t size = type_size(type);
    if (remaining() < size)
      parse::fail(name_, 0, std::string("truncated binary PLY: unexpected end of data in ") + what);
    unsigned char raw[8];
    std::memcpy(raw, body_.data() + pos_, size);
    pos_ += size;
    const bool swap =
        (encoding_ == PlyEncoding::kLittleEndian) != (std::endian::native == std::endian::little);
    if (swap) std::reverse(raw, raw + size);
    return decode(type, raw);
  }

  static double decode(PlyType type, const unsigned char* raw) {
    switch (type) {
      case PlyType::kInt8:
        return static_cast<std::int8_t>(raw[0]);
      case PlyType::kUInt8:
        return raw[0];
      case PlyType::kInt16:
        return copy_as<std::int16_t>(raw);
      case PlyType::kUInt16:
        return copy_as<std::uint16_t>(raw);
      case PlyType::kInt32:
        return copy_as<std::int32_t>(raw);
      case PlyType::kUInt32:
        return copy_as<std::uint32_t>(raw);
      case PlyType::kFloat32:
        return copy_as<float>(raw);
      case PlyType::kFloat64:
        return copy_as<double>(raw);
    }
    return 0;
  }

  template <typename T>
  static T copy_as(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }

  void skip_space() {
    while (pos_ < body_.size() && parse::is_space(body_[pos_])) {
      if (body_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  double read_ascii(const char* what) {
    skip_space();
    std::size_t end = pos_;
    while (end < body_.size() && !parse::is_space(body_[end])) ++end;
    const std::string_view token = body_.substr(pos_, end - pos_);
    pos_ = end;
    if (token.empty())
      parse::fail(name_, line_, std::string("truncated PLY: unexpected end of file in ") + what);
    double value = 0;
    if (!parse::to_double(token, value))
      parse::fail(name_, line_, std::string("bad number ") + parse::quote(token) + " in " + what);
    return value;
  }

  std::string_view body_;
  PlyEncoding encoding_;
  const std::string& name_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 0;
};

// Smallest number of bytes one instance of `element` can take: refuses absurd counts up front.
std::uint64_t min_element_bytes(const PlyElement& element, PlyEncoding encoding) {
  std::uint64_t bytes = 0;
  for (const PlyProperty& p : element.properties)
    bytes += encoding == PlyEncoding::kAscii ? 2 : type_size(p.is_list ? p.count_type : p.type);
  return bytes;
}

bool is_face_list(const PlyProperty& p) {
  return p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}

std::int64_t read_list_count(PlyBodyReader& body, const PlyProperty& p, const std::string& name) {
  const double count = body.read(p.count_type, "list count");
  // Every list entry needs at least one byte, so a longer list cannot be in the file.
  if (!(count >= 0) || count > static_cast<double>(body.remaining()) || count != std::floor(count))
    parse::fail(name, body.line(), "bad PLY list length " + std::to_string(count));
  return static_cast<std::int64_t>(count);
}

void read_element(PlyBodyReader& body, const PlyElement& element, PolygonSoup& soup,
                  const std::string& name) {
  const bool is_vertex = element.name == "vertex";
  const bool is_face = element.name == "face";
  for (std::uint64_t i = 0; i < element.count; ++i) {
    Vec3 p(0, 0, 0);
    const std::uint32_t line = body.line();
    for (const PlyProperty& property : element.properties) {
      if (!property.is_list) {
        const double value = body.read(property.type, element.name.c_str());
        if (is_vertex && property.name.size() == 1 && property.name[0] >= 'x' &&
            property.name[0] <= 'z')
          p[property.name[0] - 'x'] = value;
        continue;
      }
      const std::int64_t n = read_list_count(body, property, name);
      const bool keep = is_face && is_face_list(property);
      for (std::int64_t k = 0; k < n; ++k) {
        const double value = body.read(property.type, "face list");
        if (!keep) continue;
        // Ascii files can hold any number here; only exact integers are indices.
        if (!(std::fabs(value) < 1e18) || value != std::floor(value))
          parse::fail(name, body.line(), "bad PLY face index " + std::to_string(value));
        soup.corners.push_back(static_cast<std::int64_t>(value));
      }
      if (keep) soup.close_polygon(line);
    }
    if (is_vertex) soup.add_point(p, line);
  }
}

void check_header(const PlyHeader& header, std::size_t body_bytes, std::size_t max_faces,
                  const std::string& name) {
  bool has_vertex = false;
  for (const PlyElement& element : header.elements) {
    if (element.name == "vertex") {
      int xyz = 0;
      for (const PlyProperty& p : element.properties)
        xyz += !p.is_list && (p.name == "x" || p.name == "y" || p.name == "z");
      if (xyz != 3) parse::fail(name, 0, "PLY vertex element lacks x, y, z properties");
      has_vertex = true;
    }
    if (element.name == "face") {
      int lists = 0;
      bool integer_indices = true;
      for (const PlyProperty& p : element.properties) {
        lists += is_face_list(p);
        if (is_face_list(p))
          integer_indices = p.type != PlyType::kFloat32 && p.type != PlyType::kFloat64;
      }
      if (lists != 1) parse::fail(name, 0, "PLY face element lacks a vertex_indices list");
      if (!integer_indices) parse::fail(name, 0, "PLY face indices must have an integer type");
      parse::check_face_limit(element.count, max_faces, name);
    }
    const std::uint64_t min_bytes = min_element_bytes(element, header.encoding);
    if (min_bytes > 0 && element.count > body_bytes / min_bytes)
      parse::fail(name, 0,
                  "PLY header declares " + std::to_string(element.count) + " '" + element.name +
                      "' elements, but only " + std::to_string(body_bytes) +
                      " bytes follow (truncated or corrupt file)");
  }
  if (!has_vertex) parse::fail(name, 0, "PLY file has no vertex element");
}

}  // namespace

PolygonSoup parse_ply(std::string_view bytes, const std::string& name, std::size_t max_faces) {
  if (bytes.empty()) parse::fail(name, 0, "empty file");
  const PlyHeader header = read_ply_header(bytes, name);
  const std::string_view body_bytes = bytes.substr(header.body_offset);
  check_header(header, body_bytes.size(), max_faces, name);
  PolygonSoup soup;
  PlyBodyReader body(body_bytes, header.encoding, name, header.body_line);
  for (const PlyElement& element : header.elements) {
    if (element.properties.empty()) continue;  // nothing to read, however large the count
    if (element.name == "vertex") {
      soup.points.reserve(element.count);
    } else if (element.name == "face") {
      soup.begin.reserve(element.count + 1);
      soup.corners.reserve(element.count * 3);
    }
    read_element(body, element, soup, name);
  }
  return soup;
}

namespace {

template <typename T>
void append_binary(std::string& out, T value) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(raw, raw + sizeof(T));
  out.append(raw, sizeof(T));
}

}  // namespace

std::string write_ply(const Mesh& mesh, bool binary) {
  std::size_t nv = 0;
  const std::vector<int> index = detail::compact_vertex_indices(mesh, nv);
  const std::size_t nf = detail::count_live_faces(mesh);
  std::string out = "ply\nformat ";
  out += binary ? "binary_little_endian" : "ascii";
  out += " 1.0\ncomment written by dynremesh\nelement vertex " + std::to_string(nv) +
         "\nproperty double x\nproperty double y\nproperty double z\nelement face " +
         std::to_string(nf) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (auto v : mesh.vertices()) {
    if (mesh.status(v).deleted()) continue;
    const Vec3& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) {
      if (binary) {
        append_binary(out, p[k]);
        continue;
      }
      if (k > 0) out += ' ';
      detail::append_double(out, p[k]);
    }
    if (!binary) out += '\n';
  }
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    const auto valence = static_cast<std::uint8_t>(mesh.valence(f));
    if (binary) {
      append_binary(out, valence);
      for (auto v : mesh.fv_range(f)) append_binary(out, static_cast<std::int32_t>(index[v.idx()]));
      continue;
    }
    out += std::to_string(valence);
    for (auto v : mesh.fv_range(f)) out += ' ' + std::to_string(index[v.idx()]);
    out += '\n';
  }
  return out;
}

}  // namespace dynremesh
