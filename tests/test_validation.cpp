// The input policy: topology report on the shared meshes, and each refused or repaired defect.
#include <gtest/gtest.h>

#include <string>

#include "core/errors.h"
#include "core/io.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

struct Expected {
  const char* file;
  std::size_t vertices, faces, edges, boundary_loops, components;
  std::int64_t genus;
};

// Counts from shared/meshes/README.md.
const Expected kSharedMeshes[] = {
    {"fandisk.obj", 6475, 12946, 19419, 0, 1, 0},  {"joint.off", 20902, 41808, 62712, 0, 1, 2},
    {"block.obj", 2132, 4272, 6408, 0, 1, 3},      {"bunny.off", 34835, 69666, 104499, 0, 1, 0},
    {"tweety.off", 7053, 14102, 21153, 0, 1, 0},   {"camelhead.off", 11381, 22704, 34084, 1, 1, 0},
    {"beetle.off", 19887, 38656, 58552, 11, 1, 0}, {"fertility.off", 4494, 9000, 13500, 0, 1, 4},
    {"kitten.off", 2500, 5000, 7500, 0, 1, 1},     {"igea.obj", 134345, 268686, 403029, 0, 1, 0},
};

class SharedMesh : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedMesh, ReportMatchesReadme) {
  const Expected& e = GetParam();
  const LoadedMesh loaded = load_mesh(std::string(DYNREMESH_MESH_DIR) + "/" + e.file);
  const ValidationReport& r = loaded.report;
  EXPECT_EQ(r.vertices, e.vertices);
  EXPECT_EQ(r.faces, e.faces);
  EXPECT_EQ(r.edges, e.edges);
  EXPECT_EQ(r.boundary_loops, e.boundary_loops);
  EXPECT_EQ(r.components, e.components);
  EXPECT_EQ(r.genus, e.genus);
  EXPECT_EQ(r.euler, 2 * std::int64_t(e.components) - 2 * e.genus - std::int64_t(e.boundary_loops));
  // README: no degenerate or duplicate faces, every vertex used, all triangles, manifold+oriented.
  EXPECT_EQ(r.zero_area_faces.count, 0u);
  EXPECT_EQ(r.duplicate_faces.count, 0u);
  EXPECT_EQ(r.isolated_vertices, 0u);
  EXPECT_EQ(r.polygons_triangulated, 0u);
  EXPECT_EQ(r.dropped_faces, 0u);
  EXPECT_EQ(r.input_vertices, e.vertices);
  EXPECT_GT(r.diagonal, 0.0);
  EXPECT_EQ(loaded.mesh.n_faces(), e.faces);
}

INSTANTIATE_TEST_SUITE_P(All, SharedMesh, ::testing::ValuesIn(kSharedMeshes), [](const auto& info) {
  std::string name = info.param.file;
  for (char& c : name)
    if (c == '.') c = '_';
  return name;
});

LoadedMesh load_obj(const std::string& text, bool repair = false) {
  return load_mesh_from_memory(text, "obj", "test.obj", {repair});
}

using dynremesh::test::error_of;

const char* kTetrahedron =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n";

TEST(Validation, ClosedTetrahedron) {
  const ValidationReport r = load_obj(kTetrahedron).report;
  EXPECT_EQ(r.vertices, 4u);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_DOUBLE_EQ(r.diagonal, std::sqrt(3.0));
}

// Two triangles sharing only vertex 0.
const char* kBowtie = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n";

TEST(Validation, BowtieVertexIsRefused) {
  const std::string message = error_of([] { load_obj(kBowtie); });
  EXPECT_NE(message.find("non-manifold vertex"), std::string::npos) << message;
  EXPECT_NE(message.find("vertex 0"), std::string::npos) << message;
}

TEST(Validation, BowtieVertexIsSplitWithRepair) {
  const LoadedMesh loaded = load_obj(kBowtie, true);
  const ValidationReport& r = loaded.report;
  EXPECT_EQ(r.nonmanifold_vertices.count, 1u);
  EXPECT_EQ(r.split_vertices, 1u);
  EXPECT_EQ(r.vertices, 6u);
  EXPECT_EQ(r.faces, 2u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.dropped_faces, 0u);
  for (auto v : loaded.mesh.vertices()) EXPECT_TRUE(loaded.mesh.is_manifold(v));
}

// Three fans of faces around one vertex, closed ones included: the cone tip of two tetrahedra.
TEST(Validation, TwoTetrahedraSharingAVertexAreSplit) {
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv -1 0 0\nv 0 -1 0\nv 0 0 -1\n"
      "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n"
      "f 1 6 5\nf 1 5 7\nf 5 6 7\nf 1 7 6\n";
  EXPECT_NE(error_of([&] { load_obj(text); }).find("non-manifold vertex"), std::string::npos);
  const ValidationReport r = load_obj(text, true).report;
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.faces, 8u);
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.genus, 0);
}

// Edge 1-2 gets a third face.
const char* kThreeFacesOnEdge =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
    "f 1 2 3\nf 2 1 4\nf 1 2 5\n";

TEST(Validation, EdgeWithThreeFacesIsRefused) {
  const std::string message = error_of([] { load_obj(kThreeFacesOnEdge); });
  EXPECT_EQ(message,
            "test.obj: 1 face rejected as non-manifold (an edge with more than two faces) "
            "(first: face 2, vertices 0 1 4)");
}

TEST(Validation, EdgeWithThreeFacesIsDroppedWithRepair) {
  const ValidationReport r = load_obj(kThreeFacesOnEdge, true).report;
  EXPECT_EQ(r.rejected_nonmanifold.count, 1u);
  ASSERT_EQ(r.rejected_nonmanifold.first.size(), 1u);
  EXPECT_EQ(r.rejected_nonmanifold.first[0].face, 2u);
  EXPECT_EQ(r.faces, 2u);
  EXPECT_EQ(r.dropped_faces, 1u);
  EXPECT_EQ(r.isolated_vertices, 1u);  // vertex 4 was only used by the dropped face
  EXPECT_EQ(r.vertices, 4u);
}

TEST(Validation, FlippedFaceIsRefused) {
  const std::string flipped =
      std::string(kTetrahedron).replace(std::string(kTetrahedron).find("f 1 4 3"), 7, "f 1 3 4");
  const std::string message = error_of([&] { load_obj(flipped); });
  EXPECT_NE(message.find("inconsistent orientation"), std::string::npos) << message;
  EXPECT_NE(message.find("face 3"), std::string::npos) << message;
  const ValidationReport r = load_obj(flipped, true).report;
  EXPECT_EQ(r.inconsistent_orientation.count, 1u);
  EXPECT_EQ(r.faces, 3u);
  EXPECT_EQ(r.boundary_loops, 1u);
}

TEST(Validation, NaNCoordinateIsRefusedWithLine) {
  const std::string off = "OFF\n4 1 0\n0 0 0\n1 0 0\nnan 1 0\n0 0 1\n3 0 1 2\n";
  EXPECT_EQ(error_of([&] { load_mesh_from_memory(off, "off", "x.off"); }),
            "x.off:5: vertex 2 has a NaN coordinate");
  const std::string inf = "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_NE(error_of([&] { load_obj(inf); }).find("test.obj:2: vertex 1 has a infinite"),
            std::string::npos);
}

TEST(Validation, NaNVertexFacesAreDroppedWithRepair) {
  const std::string text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\nf 1 2 3\nf 1 2 4\n";
  const ValidationReport r = load_obj(text, true).report;
  EXPECT_EQ(r.nan_inf_coords.count, 1u);
  EXPECT_EQ(r.faces, 1u);
  EXPECT_EQ(r.dropped_faces, 1u);
  EXPECT_EQ(r.vertices, 3u);
}

TEST(Validation, OutOfRangeIndexIsRefused) {
  const std::string message = error_of([] { load_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"); });
  EXPECT_EQ(message, "test.obj:4: face 0 has out-of-range vertex index 8; the file has 3 vertices");
}

TEST(Validation, NegativeIndexIsRefused) {
  const std::string off = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n";
  const std::string message = error_of([&] { load_mesh_from_memory(off, "off", "n.off"); });
  EXPECT_NE(message.find("n.off:6: face 0 has out-of-range vertex index -1 (negative)"),
            std::string::npos)
      << message;
  // OBJ: a relative index reaching before the first vertex, and the invalid index 0.
  EXPECT_NE(error_of([] { load_obj("v 0 0 0\nv 1 0 0\nf -1 -2 -3\n"); }).find("out-of-range"),
            std::string::npos);
  EXPECT_NE(error_of([] { load_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"); }).find("out-of-range"),
            std::string::npos);
}

TEST(Validation, OutOfRangeFacesAreDroppedWithRepair) {
  const ValidationReport r = load_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n", true).report;
  EXPECT_EQ(r.out_of_range_indices.count, 1u);
  EXPECT_EQ(r.faces, 1u);
  EXPECT_EQ(r.dropped_faces, 1u);
}

TEST(Validation, ZeroAreaAndDuplicateFacesAreAlwaysRemoved) {
  const std::string text = std::string(kTetrahedron) +
                           "v 2 0 0\n"
                           "f 1 1 2\n"   // repeated vertex
                           "f 1 2 5\n"   // collinear: (0,0,0) (1,0,0) (2,0,0)
                           "f 1 2\n"     // too few vertices
                           "f 3 2 1\n";  // duplicate of face 0, other orientation
  const ValidationReport r = load_obj(text).report;
  EXPECT_EQ(r.zero_area_faces.count, 3u);
  EXPECT_EQ(r.duplicate_faces.count, 1u);
  ASSERT_FALSE(r.duplicate_faces.first.empty());
  EXPECT_EQ(r.duplicate_faces.first[0].face, 7u);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.isolated_vertices, 1u);
}

TEST(Validation, PolygonsAreFanTriangulated) {
  const ValidationReport r = load_obj(
                                 "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 2 0\n"
                                 "f 1 2 3 4\nf 4 3 5\n")
                                 .report;
  EXPECT_EQ(r.polygons_triangulated, 1u);
  EXPECT_EQ(r.input_polygons, 2u);
  EXPECT_EQ(r.input_triangles, 3u);
  EXPECT_EQ(r.faces, 3u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.euler, 1);
}

// Disjoint triangles have three edges each, more than a closed mesh's 1.5 per face.
TEST(Validation, ManyDisjointTriangles) {
  std::string text;
  for (int i = 0; i < 2000; ++i) {
    text += "v " + std::to_string(i) + " 0 0\nv " + std::to_string(i) + " 1 0\nv " +
            std::to_string(i) + " 0 1\n";
    text += "f " + std::to_string(3 * i + 1) + " " + std::to_string(3 * i + 2) + " " +
            std::to_string(3 * i + 3) + "\n";
  }
  const ValidationReport r = load_obj(text).report;
  EXPECT_EQ(r.faces, 2000u);
  EXPECT_EQ(r.edges, 6000u);
  EXPECT_EQ(r.components, 2000u);
  EXPECT_EQ(r.boundary_loops, 2000u);
  EXPECT_EQ(r.genus, 0);
}

TEST(Validation, IsolatedVerticesAreNotAdded) {
  const ValidationReport r = load_obj("v 0 0 0\nv 9 9 9\nv 1 0 0\nv 0 1 0\nf 1 3 4\n").report;
  EXPECT_EQ(r.isolated_vertices, 1u);
  EXPECT_EQ(r.vertices, 3u);
  EXPECT_EQ(r.input_vertices, 4u);
  EXPECT_EQ(r.to_json()["defects"]["isolated_vertices_policy"], "not added to the mesh");
}

TEST(Validation, NoFacesIsRefused) {
  EXPECT_NE(error_of([] { load_obj("v 0 0 0\n"); }).find("no faces"), std::string::npos);
  EXPECT_NE(error_of([] { load_obj("v 0 0 0\nf 1 1 1\n"); }).find("no valid faces"),
            std::string::npos);
}

TEST(Validation, MaxFacesIsALimitError) {
  EXPECT_THROW(load_mesh_from_memory(kTetrahedron, "obj", "t.obj", {false, 3}), LimitError);
  const std::string message = error_of([] {
    load_mesh_from_memory("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n", "off", "t.off",
                          {false, 1});
  });
  EXPECT_NE(message.find("limit of 1"), std::string::npos) << message;
  // Polygons count by the triangles they become.
  EXPECT_THROW(load_mesh_from_memory("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", "obj",
                                     "q.obj", {false, 1}),
               LimitError);
}

TEST(Validation, ReportJsonAndSummary) {
  const ValidationReport r = load_obj(kTetrahedron).report;
  const nlohmann::json j = r.to_json();
  EXPECT_EQ(j["faces"], 4);
  EXPECT_EQ(j["genus"], 0);
  EXPECT_EQ(j["defects"]["rejected_nonmanifold"]["count"], 0);
  EXPECT_NE(r.summary().find("genus 0"), std::string::npos);
}

TEST(Validation, MeasureTopologySkipsDeletedElements) {
  LoadedMesh loaded = load_obj(kTetrahedron);
  Mesh& mesh = loaded.mesh;
  mesh.delete_face(*mesh.faces().begin(), false);
  ValidationReport r;
  measure_topology(mesh, r);
  EXPECT_EQ(r.faces, 3u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.boundary_loops, 1u);
  EXPECT_EQ(r.euler, 1);
  EXPECT_EQ(r.genus, 0);
}

}  // namespace
}  // namespace dynremesh
