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

Mesh cube(int n, double size) {
  // Lattice points (i, j, k) in [0, n]^3 on the surface, welded through a map.
  Mesh m;
  std::map<std::array<int, 3>, VertexHandle> at;
  auto vertex = [&](std::array<int, 3> ijk) {
    auto it = at.find(ijk);
    if (it != at.end()) return it->second;
    const Vec3 p(size * ijk[0] / n, size * ijk[1] / n, size * ijk[2] / n);
    return at[ijk] = m.add_vertex(p);
  };
  // Each side: a fixed axis at 0 or n, and two running axes ordered so that the normal points out.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      int u = (axis + 1) % 3, w = (axis + 2) % 3;
      if (side == 0) std::swap(u, w);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          auto corner = [&](int da, int db) {
            std::array<int, 3> ijk{};
            ijk[axis] = side * n;
            ijk[u] = a + da;
            ijk[w] = b + db;
            return vertex(ijk);
          };
          m.add_face(corner(0, 0), corner(1, 0), corner(1, 1));
          m.add_face(corner(0, 0), corner(1, 1), corner(0, 1));
        }
    }
  return m;
}

Mesh thin_disc(double radius, double thickness, int sectors, int rings, int rim) {
  // The profile in the (r, z) half plane from the top pole to the bottom pole: the top face
  // outward, the rim's half circle around (radius, 0), the bottom face inward.
  const double h = 0.5 * thickness;
  std::vector<std::pair<double, double>> profile;
  for (int i = 1; i <= rings; ++i) profile.emplace_back(radius * i / rings, h);
  for (int i = 1; i < rim; ++i) {
    const double a = M_PI * (0.5 - static_cast<double>(i) / rim);
    profile.emplace_back(radius + h * std::cos(a), h * std::sin(a));
  }
  for (int i = rings; i >= 1; --i) profile.emplace_back(radius * i / rings, -h);
  Mesh m;
  const VertexHandle top = m.add_vertex(Vec3(0, 0, h));
  std::vector<std::vector<VertexHandle>> ring(profile.size());
  for (std::size_t k = 0; k < profile.size(); ++k)
    for (int s = 0; s < sectors; ++s) {
      const double t = 2 * M_PI * s / sectors;
      const auto [r, z] = profile[k];
      ring[k].push_back(m.add_vertex(Vec3(r * std::cos(t), r * std::sin(t), z)));
    }
  const VertexHandle bottom = m.add_vertex(Vec3(0, 0, -h));
  for (int s = 0; s < sectors; ++s) {
    const int n = (s + 1) % sectors;
    m.add_face(top, ring[0][s], ring[0][n]);
    for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
      m.add_face(ring[k][s], ring[k + 1][s], ring[k + 1][n]);
      m.add_face(ring[k][s], ring[k + 1][n], ring[k][n]);
    }
    m.add_face(bottom, ring.back()[n], ring.back()[s]);
  }
  return m;
}

}  // namespace dynremesh::test
