// Object File Format: a header keyword (OFF, COFF, NOFF, CNOFF, STOFF, ...), the counts
// "V F E", V vertex lines (extra values such as colours or normals are ignored) and F face lines
// "n i0 ... in-1 [colour]". '#' comments and blank lines are allowed anywhere; CRLF works.
#include <string>

#include "core/io.h"
#include "core/polygon_soup.h"

namespace dynremesh {
namespace {

// Smallest possible vertex line ("0 0 0\n") and face line ("3 0 1 2\n"): used to refuse a header
// whose counts cannot fit in the rest of the file, before reserving memory for them.
constexpr std::uint64_t kMinVertexBytes = 6;
constexpr std::uint64_t kMinFaceBytes = 8;

// Next line with content, comment removed; false at end of data.
bool next_content_line(parse::LineReader& reader, std::string_view& content) {
  std::string_view line;
  while (reader.next(line)) {
    content = parse::strip_comment(line);
    std::string_view probe = content;
    if (!parse::next_token(probe).empty()) return true;
  }
  return false;
}

bool is_off_keyword(std::string_view token) {
  if (token.size() < 3 || token.substr(token.size() - 3) != "OFF") return false;
  for (char c : token.substr(0, token.size() - 3))
    if (c != 'S' && c != 'T' && c != 'C' && c != 'N') return false;  // nOFF/4OFF: not 3D
  return true;
}

struct OffHeader {
  std::uint64_t vertices = 0;
  std::uint64_t faces = 0;
};

// Reads the keyword and the three counts (which may share the keyword's line or follow it).
OffHeader read_off_header(parse::LineReader& reader, const std::string& name) {
  std::string_view rest;
  if (!next_content_line(reader, rest)) parse::fail(name, 0, "empty file (no OFF header)");
  const std::string_view keyword = parse::next_token(rest);
  if (!is_off_keyword(keyword))
    parse::fail(name, reader.line_number(),
                "not an OFF file (header " + parse::quote(keyword) + ", expected OFF)");
  std::int64_t counts[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    std::string_view token = parse::next_token(rest);
    while (token.empty()) {
      if (!next_content_line(reader, rest))
        parse::fail(name, reader.line_number(), "truncated OFF header (missing counts)");
      token = parse::next_token(rest);
    }
    if (!parse::to_int(token, counts[k]) || counts[k] < 0)
      parse::fail(name, reader.line_number(),
                  "OFF header count " + parse::quote(token) + " is not a non-negative integer");
  }
  return {static_cast<std::uint64_t>(counts[0]), static_cast<std::uint64_t>(counts[1])};
}

void check_counts_fit(const OffHeader& header, std::uint64_t remaining, const std::string& name,
                      std::uint32_t line) {
  const bool fits = header.vertices <= remaining / kMinVertexBytes &&
                    header.faces <= remaining / kMinFaceBytes &&
                    header.vertices * kMinVertexBytes + header.faces * kMinFaceBytes <=
                        remaining + 1;  // the last line may lack its newline
  if (!fits)
    parse::fail(name, line,
                "OFF header declares " + std::to_string(header.vertices) + " vertices and " +
                    std::to_string(header.faces) + " faces, but only " + std::to_string(remaining) +
                    " bytes follow (truncated or corrupt file)");
}

void read_off_vertex(parse::LineReader& reader, PolygonSoup& soup, const std::string& name) {
  std::string_view rest;
  if (!next_content_line(reader, rest))
    parse::fail(name, reader.line_number(),
                "truncated file: expected vertex " + std::to_string(soup.points.size()));
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    const std::string_view token = parse::next_token(rest);
    if (!parse::to_double(token, p[k]))
      parse::fail(name, reader.line_number(),
                  "vertex coordinate " + parse::quote(token) + " is not a number");
  }
  soup.add_point(p, reader.line_number());
}

void read_off_face(parse::LineReader& reader, PolygonSoup& soup, const std::string& name) {
  std::string_view rest;
  const std::size_t face = soup.num_polygons();
  if (!next_content_line(reader, rest))
    parse::fail(name, reader.line_number(),
                "truncated file: expected face " + std::to_string(face));
  const std::uint32_t line = reader.line_number();
  std::int64_t n = 0;
  const std::string_view count = parse::next_token(rest);
  // A face needs at least n tokens on its line, so n is bounded by the line length.
  if (!parse::to_int(count, n) || n < 0 || static_cast<std::uint64_t>(n) > rest.size())
    parse::fail(name, line,
                "face " + std::to_string(face) + ": bad vertex count " + parse::quote(count));
  for (std::int64_t k = 0; k < n; ++k) {
    const std::string_view token = parse::next_token(rest);
    std::int64_t index = 0;
    if (!parse::to_int(token, index))
      parse::fail(name, line,
                  "face " + std::to_string(face) + ": vertex index " + parse::quote(token) +
                      " is not an integer");
    soup.corners.push_back(index);
  }
  soup.close_polygon(line);
}

}  // namespace

PolygonSoup parse_off(std::string_view bytes, const std::string& name, std::size_t max_faces) {
  PolygonSoup soup;
  parse::LineReader reader(bytes);
  const OffHeader header = read_off_header(reader, name);
  parse::check_face_limit(header.faces, max_faces, name);
  check_counts_fit(header, reader.remaining(), name, reader.line_number());
  soup.points.reserve(header.vertices);
  soup.point_lines.reserve(header.vertices);
  soup.begin.reserve(header.faces + 1);
  soup.polygon_lines.reserve(header.faces);
  soup.corners.reserve(header.faces * 3);
  for (std::uint64_t i = 0; i < header.vertices; ++i) read_off_vertex(reader, soup, name);
  for (std::uint64_t i = 0; i < header.faces; ++i) read_off_face(reader, soup, name);
  return soup;
}

std::string write_off(const Mesh& mesh) {
  std::size_t nv = 0;
  const std::vector<int> index = detail::compact_vertex_indices(mesh, nv);
  const std::size_t nf = detail::count_live_faces(mesh);
  std::string out = "OFF\n" + std::to_string(nv) + " " + std::to_string(nf) + " 0\n";
  out.reserve(out.size() + nv * 40 + nf * 24);
  for (auto v : mesh.vertices()) {
    if (mesh.status(v).deleted()) continue;
    const Vec3& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) {
      if (k > 0) out += ' ';
      detail::append_double(out, p[k]);
    }
    out += '\n';
  }
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    out += std::to_string(mesh.valence(f));
    for (auto v : mesh.fv_range(f)) {
      out += ' ';
      out += std::to_string(index[v.idx()]);
    }
    out += '\n';
  }
  return out;
}

}  // namespace dynremesh
