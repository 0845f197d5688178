// `dynremesh edit`: vertex set files, the transform, and the exit codes.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/io.h"
#include "core/vertex_set_file.h"
#include "tests/test_mesh_fixtures.h"

namespace dynremesh {
namespace {

namespace fs = std::filesystem;

class EditCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dynremesh_edit_" + std::to_string(getpid()));
    fs::create_directories(dir_);
    const Mesh m = test::flat_grid(10);
    write_mesh(m, path("in.off"));
    std::ofstream roi(path("roi.txt")), handle(path("handle.json"));
    roi << "# region: the middle of the grid\n";
    for (auto v : m.vertices()) {
      const Vec3 p = m.point(v);
      if (std::hypot(p[0] - 0.5, p[1] - 0.5) <= 0.4) roi << v.idx() << "\n";
    }
    handle << "{\"indices\": [60]}\n";  // the centre vertex (5, 5)
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  std::string args(const std::string& roi, const std::string& handle,
                   const std::string& transform) const {
    return "edit " + path("in.off") + " " + path("out.off") + " --roi " + path(roi) + " --handle " +
           path(handle) + " --transform " + transform;
  }
  fs::path dir_;
};

const char* kLift = "1,0,0,0,0,1,0,0,0,0,1,0.2,0,0,0,1";

TEST_F(EditCli, LiftsTheHandle) {
  const auto [code, out] = test::run_cli(args("roi.txt", "handle.json", kLift));
  ASSERT_EQ(code, 0) << out;
  const Mesh result = load_mesh(path("out.off")).mesh;
  EXPECT_NEAR(result.point(VertexHandle(60))[2], 0.2, 1e-12);
  EXPECT_EQ(result.point(VertexHandle(0))[2], 0.0);
  EXPECT_NE(out.find("\"moved_vertices\""), std::string::npos);
}

TEST_F(EditCli, RemeshesAfterTheEdit) {
  // Once, and with --repeat: each update the edit, D moved and one step, the edit of the next
  // side by side with the remesh of this one (edit_pipeline.h), timed.
  for (const char* extra : {" --remesh-target-edge-rel 1", " --repeat 5 --remesh approach1"}) {
    const auto [code, out] = test::run_cli(args("roi.txt", "handle.json", kLift) + extra);
    ASSERT_EQ(code, 0) << out;
    EXPECT_NE(out.find("\"remesh\""), std::string::npos) << out;
    EXPECT_NE(out.find("\"fold_overs\": 0"), std::string::npos) << out;
    EXPECT_GT(load_mesh(path("out.off")).mesh.n_faces(), 0u);
    if (std::string(extra).find("--repeat") != std::string::npos) {
      EXPECT_NE(out.find("\"updates_per_second\": {"), std::string::npos) << out;
    }
  }
}

TEST_F(EditCli, RemeshApproachesAndNone) {
  for (const char* approach : {"approach1", "approach2"}) {
    const auto [code, out] = test::run_cli(args("roi.txt", "handle.json", kLift) + " --remesh " +
                                           approach + " --remesh-iterations 3");
    ASSERT_EQ(code, 0) << out;
    EXPECT_NE(out.find(std::string("\"approach\": \"") + approach + "\""), std::string::npos)
        << out;
    EXPECT_NE(out.find("\"fold_overs\": 0"), std::string::npos) << out;
    EXPECT_NE(out.find("\"relifted_vertices\""), std::string::npos) << out;
  }
  auto [code, out] = test::run_cli(args("roi.txt", "handle.json", kLift) + " --remesh none");
  ASSERT_EQ(code, 0) << out;
  EXPECT_EQ(out.find("\"remesh\""), std::string::npos) << out;
  std::tie(code, out) = test::run_cli(args("roi.txt", "handle.json", kLift) +
                                      " --remesh none --remesh-target-edge-rel 1");
  EXPECT_EQ(code, 2) << out;
  EXPECT_NE(out.find("--remesh-target-edge-rel"), std::string::npos) << out;
  std::tie(code, out) = test::run_cli(args("roi.txt", "handle.json", kLift) + " --remesh both");
  EXPECT_EQ(code, 2) << out;
}

TEST_F(EditCli, BadInputNamesTheFileAndLine) {
  std::ofstream(path("bad.txt")) << "60\n61\nsixty-two\n";
  auto [code, out] = test::run_cli(args("bad.txt", "handle.json", kLift));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("bad.txt:3"), std::string::npos) << out;

  std::ofstream(path("range.txt")) << "60\n\n1000\n";
  std::tie(code, out) = test::run_cli(args("roi.txt", "range.txt", kLift));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("range.txt:3"), std::string::npos) << out;

  std::ofstream(path("outside.txt")) << "0\n";  // a corner: not in the region
  std::tie(code, out) = test::run_cli(args("roi.txt", "outside.txt", kLift));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("outside.txt:1"), std::string::npos) << out;

  std::tie(code, out) = test::run_cli(args("roi.txt", "handle.json", "1,0,0"));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("--transform"), std::string::npos) << out;

  std::ofstream(path("broken.json")) << "[60, \"x\"]";
  std::tie(code, out) = test::run_cli(args("roi.txt", "broken.json", kLift));
  EXPECT_EQ(code, 2);
  EXPECT_NE(out.find("broken.json: indices[1]"), std::string::npos) << out;
}

TEST(VertexSetFile, TextAndJsonForms) {
  EXPECT_EQ(parse_vertex_set("1\n 2 # two\n\n3\n", "a.txt", 5).indices,
            (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(parse_vertex_set("[4, 0]", "a.json", 5).indices, (std::vector<int>{4, 0}));
  EXPECT_EQ(parse_vertex_set("{\"indices\": [2]}", "a.json", 5).indices, (std::vector<int>{2}));
  EXPECT_NE(test::error_of([] { parse_vertex_set("# nothing\n", "e.txt", 5); }).find("no vertex"),
            std::string::npos);
  EXPECT_NE(test::error_of([] { parse_vertex_set("1\n-1\n", "n.txt", 5); }).find("n.txt:2"),
            std::string::npos);
}

}  // namespace
}  // namespace dynremesh
