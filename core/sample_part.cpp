#include "core/sample_part.h"

#include <array>
#include <vector>

namespace dynremesh {

Mesh make_bracket(int side_segments) {
  // The L profile, counter-clockwise seen from +z.
  const std::vector<std::array<double, 2>> profile = {{0, 0}, {4, 0}, {4, 1},
                                                      {1, 1}, {1, 3}, {0, 3}};
  const double depth = 2.0;
  const int n = static_cast<int>(profile.size());
  const int layers = std::max(1, side_segments);
  Mesh m;
  std::vector<std::vector<VertexHandle>> ring(layers + 1);
  for (int l = 0; l <= layers; ++l)
    for (const auto& p : profile)
      ring[l].push_back(m.add_vertex(Vec3(p[0], p[1], depth * l / layers)));
  // Sides: quads between consecutive layers, outward normals.
  for (int l = 0; l < layers; ++l)
    for (int i = 0; i < n; ++i) {
      const int j = (i + 1) % n;
      m.add_face(ring[l][i], ring[l][j], ring[l + 1][j]);
      m.add_face(ring[l][i], ring[l + 1][j], ring[l + 1][i]);
    }
  // Caps: the L is not convex, so triangulate it as two convex parts (the foot and the upright).
  const std::vector<std::array<int, 3>> cap = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}};
  for (const auto& t : cap) {
    m.add_face(ring[0][t[0]], ring[0][t[2]], ring[0][t[1]]);                 // bottom faces -z
    m.add_face(ring[layers][t[0]], ring[layers][t[1]], ring[layers][t[2]]);  // top faces +z
  }
  return m;
}

}  // namespace dynremesh
