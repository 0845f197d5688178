#include "core/aabb_tree.h"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "core/geometry.h"

namespace dynremesh {

namespace {

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.sqrnorm();
  if (len2 <= 0.0) return a;
  const double t = std::clamp(OpenMesh::dot(p - a, ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

// A zero-area triangle is the union of its three edges.
Vec3 closest_point_on_degenerate_triangle(const Vec3& p, const Vec3& a, const Vec3& b,
                                          const Vec3& c) {
  const std::array<Vec3, 3> candidates = {closest_point_on_segment(p, a, b),
                                          closest_point_on_segment(p, b, c),
                                          closest_point_on_segment(p, c, a)};
  Vec3 best = candidates[0];
  double best_d2 = (best - p).sqrnorm();
  for (int i = 1; i < 3; ++i) {
    const double d2 = (candidates[i] - p).sqrnorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = candidates[i];
    }
  }
  return best;
}

constexpr std::uint32_t kLeafSize = 4;

}  // namespace

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  using OpenMesh::dot;
  const Vec3 ab = b - a;
  const Vec3 ac = c - a;
  const Vec3 ap = p - a;

  // Vertex region A.
  const double d1 = dot(ab, ap);
  const double d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;

  // Vertex region B.
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp);
  const double d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;

  // Edge region AB. For a non-zero edge the dot-product conditions alone guarantee that p
  // projects inside AB, so this is right even for collinear corners; a zero-length edge
  // (d1 - d3 = |ab|^2 = 0) says nothing, so those go to the degenerate fallback.
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    if (!(d1 - d3 > 0.0)) return closest_point_on_degenerate_triangle(p, a, b, c);
    return a + (d1 / (d1 - d3)) * ab;
  }

  // Vertex region C.
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp);
  const double d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;

  // Edge region AC.
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    if (!(d2 - d6 > 0.0)) return closest_point_on_degenerate_triangle(p, a, b, c);
    return a + (d2 / (d2 - d6)) * ac;
  }

  // Edge region BC.
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double bc_len2 = (d4 - d3) + (d5 - d6);
    if (!(bc_len2 > 0.0)) return closest_point_on_degenerate_triangle(p, a, b, c);
    return b + ((d4 - d3) / bc_len2) * (c - b);
  }

  // Face region. va + vb + vc equals |ab x ac|^2; for a (nearly) collinear triangle the
  // barycentric coordinates are rounding noise, so fall back to the edges.
  const double denom = va + vb + vc;
  const double area2 = cross(ab, ac).sqrnorm();
  if (!(denom > 0.0) || area2 <= 1e-24 * ab.sqrnorm() * ac.sqrnorm())
    return closest_point_on_degenerate_triangle(p, a, b, c);
  const double v = vb / denom;
  const double w = vc / denom;
  return a + v * ab + w * ac;
}

double Box3::sqr_distance(const Vec3& p) const {
  double d2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (p[i] < min[i]) {
      const double d = min[i] - p[i];
      d2 += d * d;
    } else if (p[i] > max[i]) {
      const double d = p[i] - max[i];
      d2 += d * d;
    }
  }
  return d2;
}

AabbTree::AabbTree(const Mesh& mesh) {
  triangles_.reserve(mesh.n_faces());
  for (const auto f : mesh.faces()) {  // faces() skips status-deleted faces
    const auto [a, b, c] = face_corners(mesh, f);
    triangles_.push_back({a, b, c, f});
  }
  if (triangles_.size() >= std::numeric_limits<std::uint32_t>::max() / 2)
    throw std::length_error("AabbTree: too many triangles");
  if (triangles_.empty()) return;
  nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
  build(0, static_cast<std::uint32_t>(triangles_.size()));
}

void AabbTree::refit(const Mesh& mesh) {
  for (Triangle& t : triangles_) {
    const auto [a, b, c] = face_corners(mesh, t.face);
    t.a = a;
    t.b = b;
    t.c = c;
  }
  // build() numbers a node before its children: in reverse order every child comes first.
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    Node& node = nodes_[i];
    Box3 box;
    if (node.count > 0) {
      for (std::uint32_t k = node.first; k < node.first + node.count; ++k)
        box.add(triangles_[k].box());
    } else {
      box.add(nodes_[node.first].box);
      box.add(nodes_[node.second].box);
    }
    node.box = box;
  }
}

// Top-down build: split at the median centroid along the longest axis of the centroid box.
// Median splits give a balanced tree of depth log2(F / kLeafSize), which keeps the recursion and
// the query stack shallow whatever the input.
std::uint32_t AabbTree::build(std::uint32_t begin, std::uint32_t end) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Box3 box, centroids;
  for (std::uint32_t i = begin; i < end; ++i) {
    const Triangle& t = triangles_[i];
    box.add(t.box());
    centroids.add((t.a + t.b + t.c) / 3.0);
  }
  nodes_[index].box = box;
  if (end - begin <= kLeafSize) {
    nodes_[index].first = begin;
    nodes_[index].count = end - begin;
    return index;
  }
  const Vec3 extent = centroids.max - centroids.min;
  int axis = 0;
  if (extent[1] > extent[axis]) axis = 1;
  if (extent[2] > extent[axis]) axis = 2;
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(triangles_.begin() + begin, triangles_.begin() + mid, triangles_.begin() + end,
                   [axis](const Triangle& s, const Triangle& t) {
                     const double cs = s.a[axis] + s.b[axis] + s.c[axis];
                     const double ct = t.a[axis] + t.b[axis] + t.c[axis];
                     // Break ties by face index so that the build is deterministic.
                     return cs < ct || (cs == ct && s.face.idx() < t.face.idx());
                   });
  const std::uint32_t left = build(begin, mid);
  const std::uint32_t right = build(mid, end);
  nodes_[index].first = left;
  nodes_[index].second = right;
  return index;
}

AabbTree::Hit AabbTree::closest_point(const Vec3& q) const {
  Hit hit;
  if (nodes_.empty()) return hit;
  // Depth-first, nearer child first, pruning boxes farther than the best hit so far. Entries
  // carry their box distance so that it is computed once per node. The tree is balanced (depth
  // <= 32 for 2^32 triangles) and the stack never holds more than depth + 1 entries.
  struct Entry {
    std::uint32_t node;
    double sqr_distance;
  };
  std::array<Entry, 128> stack;
  std::size_t top = 0;
  stack[top++] = {0, nodes_[0].box.sqr_distance(q)};
  while (top > 0) {
    const Entry entry = stack[--top];
    if (entry.sqr_distance >= hit.sqr_distance) continue;
    const Node& node = nodes_[entry.node];
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Triangle& t = triangles_[i];
        const Vec3 p = closest_point_on_triangle(q, t.a, t.b, t.c);
        const double d2 = (p - q).sqrnorm();
        if (d2 < hit.sqr_distance) {
          hit.sqr_distance = d2;
          hit.point = p;
          hit.face = t.face;
        }
      }
      continue;
    }
    const Entry left{node.first, nodes_[node.first].box.sqr_distance(q)};
    const Entry right{node.second, nodes_[node.second].box.sqr_distance(q)};
    // Push the farther child first so that the nearer one is popped (and tightens the bound)
    // first.
    const bool left_nearer = left.sqr_distance <= right.sqr_distance;
    const Entry& nearer = left_nearer ? left : right;
    const Entry& farther = left_nearer ? right : left;
    if (farther.sqr_distance < hit.sqr_distance) stack[top++] = farther;
    if (nearer.sqr_distance < hit.sqr_distance) stack[top++] = nearer;
  }
  return hit;
}

void AabbTree::faces_overlapping(const Box3& box, std::vector<FaceHandle>& out) const {
  if (nodes_.empty() || box.empty()) return;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[stack.back()];
    stack.pop_back();
    if (!node.box.overlaps(box)) continue;
    if (node.count > 0) {
      for (std::uint32_t i = node.first; i < node.first + node.count; ++i) {
        const Triangle& t = triangles_[i];
        if (t.box().overlaps(box)) out.push_back(t.face);
      }
      continue;
    }
    stack.push_back(node.second);
    stack.push_back(node.first);
  }
}

}  // namespace dynremesh
