#pragma once
// Turning a polygon soup into a Mesh, with the checks and repairs of the input policy, and the
// report that says what was found. Policy (see README, "Mesh input"):
//  * defects that lose or change geometry (NaN/Inf coordinates, out-of-range indices, faces that
//    would make an edge non-manifold or contradict the orientation of their neighbours,
//    non-manifold vertices, no faces at all) throw InputError naming the first occurrence;
//  * with repair, offending faces are dropped (and counted) and non-manifold vertices are split
//    into one copy per fan of faces;
//  * zero-area and duplicate faces are always removed, with a warning, and counted;
//  * isolated vertices (used by no kept face) are counted and not added to the mesh.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/polygon_soup.h"

namespace dynremesh {

struct LoadOptions {
  bool repair = false;
  std::size_t max_faces = 50'000'000;
};

// A counted defect with the first few occurrences: face = 0-based polygon index in the file,
// vertices = 0-based vertex indices (of the triangle, for polygons that were fan-triangulated).
struct FaceDefects {
  static constexpr std::size_t kSamples = 5;
  struct Sample {
    std::size_t face = 0;
    std::vector<std::int64_t> vertices;
  };
  std::size_t count = 0;
  std::vector<Sample> first;

  void add(std::size_t face, std::vector<std::int64_t> vertices) {
    if (first.size() < kSamples) first.push_back({face, std::move(vertices)});
    ++count;
  }
  // "face 3810, vertices 17 42 99"
  std::string describe_first() const;
};

struct VertexDefects {
  static constexpr std::size_t kSamples = 5;
  std::size_t count = 0;
  std::vector<std::int64_t> first;  // 0-based vertex indices in the file

  void add(std::int64_t vertex) {
    if (first.size() < kSamples) first.push_back(vertex);
    ++count;
  }
};

struct ValidationReport {
  std::string source;  // file name
  std::string format;
  bool repair = false;

  // What the file contained.
  std::size_t input_vertices = 0;
  std::size_t input_polygons = 0;
  std::size_t input_triangles = 0;  // after fan triangulation

  // The resulting mesh (non-deleted elements).
  std::size_t vertices = 0;
  std::size_t faces = 0;
  std::size_t edges = 0;
  std::size_t components = 0;  // connected components of faces
  std::size_t boundary_loops = 0;
  std::int64_t euler = 0;  // V - E + F
  std::int64_t genus = 0;  // from euler = 2C - 2g - B
  Vec3 bbox_min{0, 0, 0};
  Vec3 bbox_max{0, 0, 0};
  double diagonal = 0;

  // Defects found in the input.
  VertexDefects nan_inf_coords;
  FaceDefects out_of_range_indices;
  FaceDefects rejected_nonmanifold;      // the edge already had two faces
  FaceDefects inconsistent_orientation;  // the halfedge was already used in the same direction
  VertexDefects nonmanifold_vertices;    // more than one fan of faces around the vertex
  FaceDefects zero_area_faces;           // includes polygons with fewer than 3 vertices
  FaceDefects duplicate_faces;           // same vertex set as an earlier face
  std::size_t isolated_vertices = 0;     // used by no kept face; not added to the mesh
  std::size_t polygons_triangulated = 0;
  std::size_t dropped_faces = 0;   // input_triangles - faces, for whatever reason
  std::size_t split_vertices = 0;  // copies added by the non-manifold-vertex repair

  nlohmann::json to_json() const;
  std::string summary() const;
};

struct LoadedMesh {
  Mesh mesh;
  ValidationReport report;
};

// Checks the soup against the policy and builds the mesh. Throws InputError / LimitError.
LoadedMesh build_mesh(const PolygonSoup& soup, const LoadOptions& options = {});

// Recomputes the topology and bounding-box fields of `report` from `mesh`, ignoring elements that
// are marked deleted.
void measure_topology(const Mesh& mesh, ValidationReport& report);

}  // namespace dynremesh
