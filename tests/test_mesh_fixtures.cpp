#include "tests/test_mesh_fixtures.h"

#include <map>

namespace dynremesh::test {

Mesh sphere(int subdivisions) {
  std::vector<Vec3> points = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  std::vector<std::array<int, 3>> tris = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                          {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      Vec3 p = (points[a] + points[b]) * 0.5;
      points.push_back(p / p.norm());
      return mid[key] = static_cast<int>(points.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (auto [a, b, c] : tris) {
      const int ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      next.push_back({a, ab, ca});
      next.push_back({ab, b, bc});
      next.push_back({ca, bc, c});
      next.push_back({ab, bc, ca});
    }
    tris = std::move(next);
  }
  Mesh m;
  std::vector<VertexHandle> v;
  for (const auto& p : points) v.push_back(m.add_vertex(p));
  for (auto [a, b, c] : tris) m.add_face(v[a], v[b], v[c]);
  return m;
}

}  // namespace dynremesh::test
