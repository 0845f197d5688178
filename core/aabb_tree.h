#pragma once
// A bounding-volume hierarchy of axis-aligned boxes over the triangles of a Mesh, for exact
// closest-point queries (distance to a surface, nearest face) and box-overlap queries
// (self-intersection candidates).
//
// The tree copies the triangle corners at construction, so it stays valid (but stale) when the
// mesh is edited afterwards; rebuild it after changing the mesh, or refit it when only the
// vertices moved. Const queries do not mutate anything and may run concurrently from several
// threads.
#include <cstdint>
#include <limits>
#include <vector>

#include "core/mesh.h"

namespace dynremesh {

// Closest point to p on the triangle (a, b, c), by Ericson's Voronoi-region method
// ("Real-Time Collision Detection", 5.1.5): 3 vertex regions, 3 edge regions, 1 face region.
// Degenerate (zero-area) triangles are handled as the union of their edges, never NaN.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// An axis-aligned box; empty() until something is added.
struct Box3 {
  Vec3 min{std::numeric_limits<double>::infinity()};
  Vec3 max{-std::numeric_limits<double>::infinity()};

  bool empty() const { return min[0] > max[0]; }
  void add(const Vec3& p) {
    min.minimize(p);
    max.maximize(p);
  }
  void add(const Box3& b) {
    min.minimize(b.min);
    max.maximize(b.max);
  }
  bool overlaps(const Box3& b) const {
    for (int i = 0; i < 3; ++i)
      if (b.min[i] > max[i] || b.max[i] < min[i]) return false;
    return true;
  }
  // Squared distance from p to the box (0 inside).
  double sqr_distance(const Vec3& p) const;
  double diagonal() const { return empty() ? 0.0 : (max - min).norm(); }
};

class AabbTree {
 public:
  // Indexes every face of `mesh` that is not status-deleted.
  explicit AabbTree(const Mesh& mesh);

  struct Hit {
    FaceHandle face;  // invalid if the tree is empty
    Vec3 point;
    double sqr_distance = std::numeric_limits<double>::infinity();
  };

  // The exact closest point on the triangle set (ties go to the first triangle found, which is
  // deterministic for a given mesh).
  Hit closest_point(const Vec3& q) const;

  // Faces whose triangle's bounding box overlaps `box` (in tree order, deterministic).
  void faces_overlapping(const Box3& box, std::vector<FaceHandle>& out) const;

  // Takes the triangles' corners from `mesh` again and recomputes every box bottom-up, keeping the
  // tree's structure: for a mesh whose vertices moved since the build (the same faces, connectivity
  // unchanged). Linear and several times cheaper than a build; the queries stay exact, only the
  // tree may fit the moved triangles less tightly than a fresh build would (slower queries after
  // large deformations).
  void refit(const Mesh& mesh);

  std::size_t size() const { return triangles_.size(); }
  bool empty() const { return triangles_.empty(); }
  Box3 bounds() const { return nodes_.empty() ? Box3{} : nodes_[0].box; }

 private:
  struct Triangle {
    Vec3 a, b, c;
    FaceHandle face;
    Box3 box() const {
      Box3 b3;
      b3.add(a);
      b3.add(b);
      b3.add(c);
      return b3;
    }
  };
  // Inner nodes have two children: `first` is the left child, the right child is `second`.
  // Leaves hold `count` > 0 consecutive triangles starting at `first`.
  struct Node {
    Box3 box;
    std::uint32_t first = 0;
    std::uint32_t second = 0;
    std::uint32_t count = 0;
  };

  std::uint32_t build(std::uint32_t begin, std::uint32_t end);

  std::vector<Triangle> triangles_;
  std::vector<Node> nodes_;
};

}  // namespace dynremesh
