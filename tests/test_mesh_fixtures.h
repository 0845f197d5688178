#pragma once
// Meshes built in code for the engine tests: planar grids, a cube-like closed surface, and access
// to the shared real meshes.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "core/errors.h"
#include "core/io.h"
#include "core/mesh.h"

namespace dynremesh::test {

// An n x n grid of squares on [0, size]^2 (z = height(x, y)), each square split along a diagonal.
template <class Height>
Mesh grid(int n, double size, Height height) {
  Mesh m;
  std::vector<VertexHandle> v;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = size * i / n, y = size * j / n;
      v.push_back(m.add_vertex(Vec3(x, y, height(x, y))));
    }
  auto at = [&](int i, int j) { return v[j * (n + 1) + i]; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.add_face(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      m.add_face(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return m;
}

inline Mesh flat_grid(int n, double size = 1.0) {
  return grid(n, size, [](double, double) { return 0.0; });
}

// A unit sphere-like closed mesh: a subdivided octahedron projected to the sphere.
Mesh sphere(int subdivisions);

// The surface of the cube [0, size]^3, each side an n x n grid of split squares, facing out.
Mesh cube(int n, double size = 1.0);

// A closed thin disc ("pill") of radius `radius` and thickness `thickness`: two flat faces joined
// by a half-round rim, a surface of revolution sampled by `sectors` around the axis, `rings` on
// each flat face and `rim` segments across the rim. Facing out. A rim thinner than a target edge
// length L is the case where one triangle of edge L bridges both faces (camelhead's lips).
Mesh thin_disc(double radius, double thickness, int sectors, int rings, int rim);

inline std::string shared_mesh(const std::string& name) {
  return std::string(DYNREMESH_MESH_DIR) + "/" + name;
}

// Runs `load` and returns the InputError message ("" if nothing was thrown).
template <typename F>
std::string error_of(F&& load) {
  try {
    load();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Runs the dynremesh CLI with `args` and returns {exit code, combined stdout and stderr}.
inline std::pair<int, std::string> run_cli(const std::string& args) {
  const std::string command = std::string(DYNREMESH_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) output.append(buffer, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace dynremesh::test
