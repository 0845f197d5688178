// Parsers and writers: round trips, format variants, and malformed files that must fail cleanly.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "core/errors.h"
#include "core/io.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

namespace fs = std::filesystem;

const std::string kMeshDir = DYNREMESH_MESH_DIR;

using dynremesh::test::error_of;

LoadedMesh from_memory(std::string_view bytes, const std::string& format, bool repair = false) {
  return load_mesh_from_memory(bytes, format, "mem." + format, {repair});
}

// Same vertex positions in the same order, and the same faces (same corner order).
void expect_same_mesh(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_faces(), b.n_faces());
  for (std::size_t i = 0; i < a.n_vertices(); ++i) {
    const Vec3& p = a.point(VertexHandle(static_cast<int>(i)));
    const Vec3& q = b.point(VertexHandle(static_cast<int>(i)));
    ASSERT_EQ(p, q) << "vertex " << i;  // bit-exact: the writers are lossless
  }
  for (std::size_t i = 0; i < a.n_faces(); ++i) {
    std::vector<int> fa, fb;
    for (auto v : a.fv_range(FaceHandle(static_cast<int>(i)))) fa.push_back(v.idx());
    for (auto v : b.fv_range(FaceHandle(static_cast<int>(i)))) fb.push_back(v.idx());
    ASSERT_EQ(fa, fb) << "face " << i;
  }
}

// kitten with coordinates nudged to doubles that need all 17 digits.
Mesh awkward_kitten() {
  Mesh mesh = load_mesh(kMeshDir + "/kitten.off").mesh;
  for (auto v : mesh.vertices()) {
    Vec3& p = mesh.point(v);
    for (int k = 0; k < 3; ++k) p[k] = std::nextafter(p[k] + 1.0 / 3.0, 10.0);
  }
  return mesh;
}

struct WriteCase {
  const char* format;
  bool binary;
};

class RoundTrip : public ::testing::TestWithParam<WriteCase> {};

TEST_P(RoundTrip, IsLosslessAndDeterministic) {
  const auto [format, binary] = GetParam();
  const Mesh mesh = awkward_kitten();
  const std::string bytes = write_mesh_to_memory(mesh, format, {binary});
  EXPECT_EQ(bytes, write_mesh_to_memory(mesh, format, {binary}));
  const LoadedMesh back = from_memory(bytes, format);
  expect_same_mesh(mesh, back.mesh);
  EXPECT_EQ(back.report.genus, 1);
  // Writing the re-read mesh gives the same bytes again.
  EXPECT_EQ(bytes, write_mesh_to_memory(back.mesh, format, {binary}));
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values(WriteCase{"obj", false}, WriteCase{"off", false},
                                           WriteCase{"ply", false}, WriteCase{"ply", true}),
                         [](const auto& info) {
                           return std::string(info.param.format) +
                                  (info.param.binary ? "_binary" : "_ascii");
                         });

TEST(Write, SkipsDeletedElementsAndRenumbers) {
  Mesh mesh = load_mesh(kMeshDir + "/kitten.off").mesh;
  const VertexHandle victim(100);
  const std::size_t faces_around = mesh.valence(victim);
  mesh.delete_vertex(victim, true);  // not garbage-collected
  for (const char* format : {"obj", "off", "ply"}) {
    const LoadedMesh back = from_memory(write_mesh_to_memory(mesh, format), format);
    EXPECT_EQ(back.report.vertices, 2499u) << format;
    EXPECT_EQ(back.report.faces, 5000u - faces_around) << format;
    EXPECT_EQ(back.report.boundary_loops, 1u) << format;
  }
}

TEST(Write, FileByExtensionAndUnknownExtension) {
  const fs::path dir = fs::temp_directory_path() / ("dynremesh_io_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const Mesh mesh = load_mesh(kMeshDir + "/fandisk.obj").mesh;
  for (const char* name : {"a.obj", "a.off", "a.ply", "A.PLY"}) {
    write_mesh(mesh, (dir / name).string());
    expect_same_mesh(mesh, load_mesh((dir / name).string()).mesh);
  }
  write_mesh(mesh, (dir / "b.ply").string(), WriteOptions{true});
  expect_same_mesh(mesh, load_mesh((dir / "b.ply").string()).mesh);
  EXPECT_THROW(write_mesh(mesh, (dir / "a.xyz").string()), InputError);
  EXPECT_THROW(write_mesh(mesh, (dir / "a.obj").string(), WriteOptions{true}), InputError);
  EXPECT_THROW(load_mesh((dir / "missing.obj").string()), InputError);
  EXPECT_THROW(load_mesh((dir / "a.xyz").string()), InputError);
  fs::remove_all(dir);
}

const char* kTetraOff =
    "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2\n";

void expect_tetrahedron(const ValidationReport& r) {
  EXPECT_EQ(r.vertices, 4u);
  EXPECT_EQ(r.faces, 4u);
  EXPECT_EQ(r.edges, 6u);
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.genus, 0);
}

TEST(Obj, VertexTextureNormalFormsCommentsAndRelativeIndices) {
  const std::string text =
      "# comment\nmtllib x.mtl\no tet\nv 0 0 0\nv 1 0 0 1.0\nv 0 1 0\r\nv 0 0 1 # tip\n"
      "vt 0 0\nvn 0 0 1\ng side\ns off\nusemtl m\n"
      "f 1/1 3/1 2/1\nf 1//1 2//1 4//1\nf -3/1/1 -2/1/1 -1/1/1\r\nf 1 4 3\n";
  expect_tetrahedron(from_memory(text, "obj").report);
}

TEST(Off, VariantsCommentsAndCrlf) {
  std::string crlf;
  for (char c : std::string(kTetraOff)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  expect_tetrahedron(from_memory(crlf, "off").report);
  // COFF with vertex and face colours, counts on the header line, comments and blank lines.
  const std::string coff =
      "COFF 4 4 6\n# colours follow\n\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
      "0 1 0 0 0 255 255\n0 0 1 9 9 9 255\n3 0 2 1 1 0 0\n3 0 1 3\n3 1 2 3 # c\n3 0 3 2\n";
  expect_tetrahedron(from_memory(coff, "off").report);
  const std::string noff =
      "NOFF\n4 4 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n0 0 1 0 0 1\n"
      "3 0 2 1\n3 0 1 3\n3 1 2 3\n3 0 3 2";  // no final newline
  expect_tetrahedron(from_memory(noff, "off").report);
}

TEST(Off, CamelheadHasCrlfLineEndings) {
  std::ifstream in(kMeshDir + "/camelhead.off", std::ios::binary);
  std::string head(8, '\0');
  in.read(head.data(), 8);
  ASSERT_EQ(head.substr(0, 5), "OFF\r\n");
  EXPECT_EQ(load_mesh(kMeshDir + "/camelhead.off").report.boundary_loops, 1u);
}

// A little binary writer for hand-made PLY and STL files.
template <typename T>
void put(std::string& out, T value, bool big_endian = false) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(raw, raw + sizeof(T));
  out.append(raw, sizeof(T));
}

// Tetrahedron as binary PLY with float coordinates, an extra vertex property, int8 list counts,
// uint indices, an extra face list and an unrelated element before and after.
std::string binary_tetra_ply(bool big_endian) {
  std::string out = std::string("ply\nformat ") +
                    (big_endian ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\ncomment hand made\nelement camera 1\nproperty list uchar short junk\n"
                    "property double zoom\nelement vertex 4\nproperty float x\nproperty float y\n"
                    "property float z\nproperty uchar red\nelement face 4\n"
                    "property list char uint vertex_indices\nproperty list uchar float texcoord\n"
                    "element edge 1\nproperty int v1\nproperty int v2\nend_header\n";
  put<std::uint8_t>(out, 2);
  put<std::int16_t>(out, 7, big_endian);
  put<std::int16_t>(out, 8, big_endian);
  put<double>(out, 1.5, big_endian);
  const float points[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& p : points) {
    for (float c : p) put<float>(out, c, big_endian);
    put<std::uint8_t>(out, 200);
  }
  const std::uint32_t faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  for (const auto& f : faces) {
    put<std::int8_t>(out, 3);
    for (std::uint32_t i : f) put<std::uint32_t>(out, i, big_endian);
    put<std::uint8_t>(out, 2);
    put<float>(out, 0.5f, big_endian);
    put<float>(out, 0.25f, big_endian);
  }
  put<std::int32_t>(out, 0, big_endian);
  put<std::int32_t>(out, 1, big_endian);
  return out;
}

TEST(Ply, BinaryBothEndiannessesWithSkippedProperties) {
  expect_tetrahedron(from_memory(binary_tetra_ply(false), "ply").report);
  expect_tetrahedron(from_memory(binary_tetra_ply(true), "ply").report);
}

TEST(Ply, AsciiWithCrlfAndExtraProperties) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\ncomment x\r\nelement vertex 4\r\nproperty double x\r\n"
      "property double y\r\nproperty double z\r\nproperty float quality\r\nelement face 4\r\n"
      "property list uchar int vertex_index\r\nproperty int flags\r\nend_header\r\n"
      "0 0 0 1\r\n1 0 0 1\r\n0 1 0 1\r\n0 0 1 1\r\n3 0 2 1 7\r\n3 0 1 3 7\r\n3 1 2 3 7\r\n"
      "3 0 3 2 7\r\n";
  expect_tetrahedron(from_memory(text, "ply").report);
}

TEST(Ply, TruncatedBinaryIsRefused) {
  const std::string full = binary_tetra_ply(false);
  const std::string message =
      error_of([&] { from_memory(full.substr(0, full.size() - 30), "ply"); });
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
}

TEST(Ply, HugeDeclaredCountIsRefusedBeforeAllocating) {
  const std::string text =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
      "vertex_indices\nend_header\n0123456789";
  const std::string message = error_of([&] { from_memory(text, "ply"); });
  EXPECT_NE(message.find("declares 1000000000000"), std::string::npos) << message;
  // An element without properties takes no bytes, however many there are: skipped, not looped.
  const std::string empty_element =
      "ply\nformat ascii 1.0\nelement nothing 1000000000000000\nelement vertex 3\n"
      "property float x\nproperty float y\nproperty float z\nelement face 1\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(from_memory(empty_element, "ply").report.faces, 1u);
}

std::string binary_tetra_stl(const std::string& header_text) {
  std::string out = header_text;
  out.resize(80, ' ');
  put<std::uint32_t>(out, 4);
  const float v[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.0f, 0, 1}};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) put<float>(out, 0);  // normal
    for (int c : f)
      for (float x : v[c]) put<float>(out, x);
    put<std::uint16_t>(out, 0);
  }
  return out;
}

TEST(Stl, BinaryIsWelded) {
  expect_tetrahedron(from_memory(binary_tetra_stl("binary"), "stl").report);
  // A binary header that starts with "solid" is still binary when the size matches.
  expect_tetrahedron(from_memory(binary_tetra_stl("solid exporter"), "stl").report);
}

TEST(Stl, AsciiIsWelded) {
  std::string text = "solid t\r\n";
  const char* v[4] = {"0 0 0", "1 0 0", "0 1 0", "0 0 1"};
  const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  for (const auto& f : faces) {
    text += "  facet normal 0 0 0\r\n    outer loop\r\n";
    for (int c : f) text += std::string("      vertex ") + v[c] + "\r\n";
    text += "    endloop\r\n  endfacet\r\n";
  }
  text += "endsolid t\r\n";
  const ValidationReport r = from_memory(text, "stl").report;
  expect_tetrahedron(r);
  EXPECT_EQ(r.input_vertices, 4u);
}

TEST(Stl, TruncatedBinaryIsRefused) {
  for (const char* header : {"binary", "solid but binary"}) {
    const std::string full = binary_tetra_stl(header);
    const std::string message =
        error_of([&] { from_memory(full.substr(0, full.size() - 20), "stl"); });
    EXPECT_NE(message.find("truncated binary STL"), std::string::npos) << message;
  }
  std::string huge = binary_tetra_stl("binary");
  huge[81] = '\x10';  // 4100 triangles declared, 4 present
  EXPECT_NE(error_of([&] { from_memory(huge, "stl"); }).find("declares 4100 triangles"),
            std::string::npos);
  huge[80] = huge[81] = huge[82] = huge[83] = '\xff';
  EXPECT_THROW(from_memory(huge, "stl"), LimitError);
}

TEST(Malformed, EmptyFiles) {
  for (const char* format : {"obj", "off", "ply", "stl"}) {
    const std::string message = error_of([&] { from_memory("", format); });
    EXPECT_FALSE(message.empty()) << format;
    EXPECT_NE(message.find("mem."), std::string::npos) << message;
  }
}

TEST(Malformed, GarbageBytesNeverCrash) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    std::string bytes(1 + rng() % 4096, '\0');
    for (char& c : bytes) c = static_cast<char>(rng());
    for (const char* format : {"obj", "off", "ply", "stl"})
      EXPECT_THROW(from_memory(bytes, format), InputError) << format << " trial " << trial;
  }
  EXPECT_NE(error_of([] { from_memory("\x01\x02garbage\xff", "off"); }).find("not an OFF file"),
            std::string::npos);
  EXPECT_NE(error_of([] { from_memory("\x01\x02garbage\xff", "ply"); }).find("not a PLY file"),
            std::string::npos);
}

// Every prefix of a valid file either loads or throws InputError; nothing else.
TEST(Malformed, EveryTruncationFailsCleanly) {
  const Mesh mesh = from_memory(kTetraOff, "off").mesh;
  const std::vector<std::pair<std::string, std::string>> files = {
      {"obj", write_mesh_to_memory(mesh, "obj")},
      {"off", write_mesh_to_memory(mesh, "off")},
      {"ply", write_mesh_to_memory(mesh, "ply")},
      {"ply", write_mesh_to_memory(mesh, "ply", {true})},
      {"stl", binary_tetra_stl("solid x")}};
  for (const auto& [format, bytes] : files)
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      try {
        from_memory(bytes.substr(0, n), format);
      } catch (const InputError&) {
      }
    }
}

TEST(Malformed, HugeOffHeaderIsRefusedBeforeAllocating) {
  const std::string message =
      error_of([] { from_memory("OFF\n1000000000000 1 0\n0 0 0\n", "off"); });
  EXPECT_NE(message.find("declares 1000000000000 vertices"), std::string::npos) << message;
  EXPECT_NE(message.find("mem.off:2"), std::string::npos) << message;
  // A face count over max_faces is a LimitError, also before allocating.
  EXPECT_THROW(from_memory("OFF\n1000000000000 1000000000000 0\n0 0 0\n", "off"), LimitError);
  EXPECT_NE(error_of([] {
              from_memory("OFF\n99999999999999999999999 1 0\n", "off");
            }).find("not a non-negative integer"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              from_memory("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000 0 1 2\n", "off");
            }).find("bad vertex count"),
            std::string::npos);
}

TEST(Malformed, FiveMegabyteLine) {
  const std::string line(5 << 20, 'x');
  const std::string off_message = error_of([&] { from_memory(line, "off"); });
  EXPECT_NE(off_message.find("not an OFF file"), std::string::npos);
  EXPECT_LT(off_message.size(), 200u);  // the garbage is not copied into the message
  EXPECT_NE(error_of([&] { from_memory(line, "obj"); }).find("no faces"), std::string::npos);
  const std::string obj_message = error_of([&] { from_memory("v 1 2 " + line + "\n", "obj"); });
  EXPECT_NE(obj_message.find("mem.obj:1: vertex coordinate 'xxx"), std::string::npos);
  EXPECT_LT(obj_message.size(), 200u);
  EXPECT_THROW(from_memory("ply\n" + line, "ply"), InputError);
  EXPECT_THROW(from_memory("solid " + line, "stl"), InputError);
}

TEST(Malformed, SyntaxErrorsNameTheLine) {
  EXPECT_EQ(error_of([] { from_memory("v 0 0 0\nv 1 0 zero\n", "obj"); }),
            "mem.obj:2: vertex coordinate 'zero' is not a number");
  EXPECT_EQ(error_of([] { from_memory("v 0 0 0\nf 1 a 3\n", "obj"); }),
            "mem.obj:2: face index 'a' is not an integer");
  const std::string short_off = error_of([] { from_memory("OFF\n3 1 0\n0 0 0\n1 0 0\n", "off"); });
  EXPECT_NE(short_off.find("mem.off:2: OFF header declares 3 vertices"), std::string::npos)
      << short_off;
  const std::string padded = "OFF\n3 1 0\n0 0 0\n1 0 0\n" + std::string(40, '\n');
  EXPECT_EQ(error_of([&] { from_memory(padded, "off"); }),
            "mem.off:44: truncated file: expected vertex 2");
}

using dynremesh::test::run_cli;

TEST(Cli, InfoAndConvert) {
  const fs::path dir = fs::temp_directory_path() / ("dynremesh_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string bad = (dir / "bad.obj").string();
  std::ofstream(bad) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n";

  auto [code, output] = run_cli("info " + bad);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(output, bad +
                        ": 1 face rejected as non-manifold (an edge with more than two faces) "
                        "(first: face 2, vertices 0 1 4)\n");

  std::tie(code, output) = run_cli("info --repair --json " + bad);
  EXPECT_EQ(code, 0) << output;
  const auto json = nlohmann::json::parse(output.substr(output.find('{')));
  EXPECT_EQ(json["faces"], 2);
  EXPECT_EQ(json["defects"]["rejected_nonmanifold"]["count"], 1);

  std::tie(code, output) = run_cli("info --max-faces 10 " + kMeshDir + "/kitten.off");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("limit of 10"), std::string::npos) << output;

  const std::string out = (dir / "kitten.ply").string();
  std::tie(code, output) = run_cli("convert " + kMeshDir + "/kitten.off " + out + " --binary");
  EXPECT_EQ(code, 0) << output;
  EXPECT_EQ(load_mesh(out).report.genus, 1);
  std::tie(code, output) =
      run_cli("convert " + kMeshDir + "/kitten.off " + (dir / "k.xyz").string());
  EXPECT_EQ(code, 2);

  std::tie(code, output) = run_cli("info --help");
  EXPECT_EQ(code, 0);
  EXPECT_NE(output.find("--repair"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dynremesh
