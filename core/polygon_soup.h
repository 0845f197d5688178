#pragma once
// A polygon soup: what a mesh file says, before any topology is built. The format parsers fill it;
// build_mesh() (validation.h) checks it and turns it into a Mesh. Indices are kept exactly as the
// file gave them (converted to 0-based, possibly out of range or negative) so that defects are
// reported against the file and judged in one place, not in four parsers.
//
// The small text/number helpers that every parser needs live here too, in namespace `parse`.
#include <charconv>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.h"
#include "core/mesh.h"

namespace dynremesh {

struct PolygonSoup {
  std::string name;    // file name, for messages
  std::string format;  // "obj", "off", "ply" or "stl"
  std::vector<Vec3> points;
  // All polygons' vertex indices, concatenated; polygon p is corners[begin[p], begin[p + 1]).
  std::vector<std::int64_t> corners;
  std::vector<std::size_t> begin{0};
  // 1-based source line of each point / polygon for text formats; empty for binary formats.
  std::vector<std::uint32_t> point_lines;
  std::vector<std::uint32_t> polygon_lines;

  std::size_t num_polygons() const { return begin.size() - 1; }
  std::span<const std::int64_t> polygon(std::size_t p) const {
    return {corners.data() + begin[p], begin[p + 1] - begin[p]};
  }
  // Ends the polygon whose corners were appended since the last call.
  void close_polygon(std::uint32_t line = 0) {
    begin.push_back(corners.size());
    if (line > 0) polygon_lines.push_back(line);
  }
  void add_point(const Vec3& p, std::uint32_t line = 0) {
    points.push_back(p);
    if (line > 0) point_lines.push_back(line);
  }
  // "name:line" for text formats, "name" otherwise.
  std::string point_location(std::size_t i) const {
    return i < point_lines.size() ? name + ":" + std::to_string(point_lines[i]) : name;
  }
  std::string polygon_location(std::size_t p) const {
    return p < polygon_lines.size() ? name + ":" + std::to_string(polygon_lines[p]) : name;
  }
};

// Parsers: bytes -> soup. They throw InputError for syntax errors and truncation, and LimitError
// when a declared face count exceeds max_faces (before allocating anything for it).
PolygonSoup parse_obj(std::string_view bytes, const std::string& name, std::size_t max_faces);
PolygonSoup parse_off(std::string_view bytes, const std::string& name, std::size_t max_faces);
PolygonSoup parse_ply(std::string_view bytes, const std::string& name, std::size_t max_faces);
PolygonSoup parse_stl(std::string_view bytes, const std::string& name, std::size_t max_faces);

namespace parse {

[[noreturn]] inline void fail(const std::string& name, std::uint32_t line, const std::string& msg) {
  throw InputError(line > 0 ? name + ":" + std::to_string(line) + ": " + msg : name + ": " + msg);
}

inline void check_face_limit(std::uint64_t faces, std::size_t max_faces, const std::string& name) {
  if (faces > max_faces)
    throw LimitError(name + ": " + std::to_string(faces) + " faces exceed the limit of " +
                     std::to_string(max_faces) + " (max_faces)");
}

// Splits a byte range into lines without copying; strips a trailing '\r' so CRLF files work.
class LineReader {
 public:
  explicit LineReader(std::string_view data) : data_(data) {}
  bool next(std::string_view& line) {
    if (pos_ >= data_.size()) return false;
    std::size_t end = data_.find('\n', pos_);
    if (end == std::string_view::npos) end = data_.size();
    line = data_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos_ = end + 1;
    ++line_;
    return true;
  }
  std::uint32_t line_number() const { return line_; }
  std::size_t remaining() const { return pos_ >= data_.size() ? 0 : data_.size() - pos_; }
  std::size_t position() const { return pos_ > data_.size() ? data_.size() : pos_; }

 private:
  std::string_view data_;
  std::size_t pos_ = 0;
  std::uint32_t line_ = 0;
};

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}

// Removes and returns the next whitespace-separated token of `s` (empty when none is left).
inline std::string_view next_token(std::string_view& s) {
  std::size_t i = 0;
  while (i < s.size() && is_space(s[i])) ++i;
  std::size_t j = i;
  while (j < s.size() && !is_space(s[j])) ++j;
  std::string_view token = s.substr(i, j - i);
  s.remove_prefix(j);
  return token;
}

// Cuts a '#' comment off the end of a line.
inline std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

// Whole-token number parsing; "nan" and "inf" parse (and are reported later as defects).
inline bool to_double(std::string_view token, double& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

inline bool to_int(std::string_view token, std::int64_t& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}

// Shortens a token for an error message, so a megabyte of garbage does not become the message.
inline std::string quote(std::string_view token) {
  constexpr std::size_t kMax = 32;
  std::string out = "'";
  for (char c : token.substr(0, kMax)) out += (c >= 32 && c < 127) ? c : '?';
  return out + (token.size() > kMax ? "...'" : "'");
}

}  // namespace parse
}  // namespace dynremesh
