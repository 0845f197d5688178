// Wavefront OBJ: `v x y z [w]` and `f i[/t][/n] ...` lines; negative indices are relative to the
// vertices read so far. Every other statement (vt, vn, g, o, s, usemtl, l, ...) is ignored.
#include <string>

#include "core/io.h"
#include "core/polygon_soup.h"

namespace dynremesh {
namespace {

Vec3 parse_obj_vertex(std::string_view rest, const std::string& name, std::uint32_t line) {
  Vec3 p;
  for (int k = 0; k < 3; ++k) {
    const std::string_view token = parse::next_token(rest);
    if (!parse::to_double(token, p[k]))
      parse::fail(name, line, "vertex coordinate " + parse::quote(token) + " is not a number");
  }
  return p;
}

// OBJ indices are 1-based; negative ones count back from the last vertex read. 0 is invalid and
// becomes -1, which the validation reports as out of range.
std::int64_t parse_obj_index(std::string_view token, std::size_t vertices_so_far,
                             const std::string& name, std::uint32_t line) {
  const std::size_t slash = token.find('/');
  const std::string_view number = token.substr(0, slash);
  std::int64_t index = 0;
  if (!parse::to_int(number, index))
    parse::fail(name, line, "face index " + parse::quote(token) + " is not an integer");
  if (index > 0) return index - 1;
  if (index < 0) return static_cast<std::int64_t>(vertices_so_far) + index;
  return -1;
}

void parse_obj_face(std::string_view rest, PolygonSoup& soup, const std::string& name,
                    std::uint32_t line) {
  for (std::string_view token = parse::next_token(rest); !token.empty();
       token = parse::next_token(rest))
    soup.corners.push_back(parse_obj_index(token, soup.points.size(), name, line));
  soup.close_polygon(line);
}

}  // namespace

PolygonSoup parse_obj(std::string_view bytes, const std::string& name, std::size_t max_faces) {
  PolygonSoup soup;
  parse::LineReader reader(bytes);
  std::string_view line;
  while (reader.next(line)) {
    std::string_view rest = parse::strip_comment(line);
    const std::string_view keyword = parse::next_token(rest);
    if (keyword == "v") {
      soup.add_point(parse_obj_vertex(rest, name, reader.line_number()), reader.line_number());
    } else if (keyword == "f" || keyword == "fo") {
      parse_obj_face(rest, soup, name, reader.line_number());
      parse::check_face_limit(soup.num_polygons(), max_faces, name);
    }
  }
  return soup;
}

std::string write_obj(const Mesh& mesh) {
  std::size_t nv = 0;
  const std::vector<int> index = detail::compact_vertex_indices(mesh, nv);
  std::string out = "# written by dynremesh\n";
  out.reserve(out.size() + nv * 40 + detail::count_live_faces(mesh) * 24);
  for (auto v : mesh.vertices()) {
    if (mesh.status(v).deleted()) continue;
    const Vec3& p = mesh.point(v);
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      detail::append_double(out, p[k]);
    }
    out += '\n';
  }
  for (auto f : mesh.faces()) {
    if (mesh.status(f).deleted()) continue;
    out += 'f';
    for (auto v : mesh.fv_range(f)) {
      out += ' ';
      out += std::to_string(index[v.idx()] + 1);
    }
    out += '\n';
  }
  return out;
}

}  // namespace dynremesh
