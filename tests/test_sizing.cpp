// Sizing fields (sizing_field.h): the curvature rule, the file formats and their errors, the
// uniform field reproducing the plain remesh to the byte, and edge lengths following the
// curvature field on a real mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>

#include "core/domain.h"
#include "core/io.h"
#include "core/remesher.h"
#include "core/sizing_field.h"
#include "tests/test_mesh_fixtures.h"

using namespace dynremesh;

namespace {

// The chord tolerance of the bunny test, times the mean input edge length.
constexpr double kBunnyTolerance = 0.1;

// Ranks with ties averaged (Spearman's rho needs them on clamped fields).
std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[order[k]] = 0.5 * (i + j);
    i = j + 1;
  }
  return r;
}

double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  const auto ra = ranks(a), rb = ranks(b);
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(ra.begin(), ra.end(), 0.0) / n;
  const double mb = std::accumulate(rb.begin(), rb.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    sab += (ra[i] - ma) * (rb[i] - mb);
    saa += (ra[i] - ma) * (ra[i] - ma);
    sbb += (rb[i] - mb) * (rb[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string remesh_bytes(const Mesh& d, const RemeshParams& p, int iterations) {
  Remesher r(d, p);
  Remesher::RunOptions run;
  run.max_iterations = iterations;
  r.run(run);
  return write_mesh_to_memory(r.result(), "off");
}

}  // namespace

TEST(Sizing, CurvatureRule) {
  // A sphere of radius 2 (kappa 0.5) at tolerance 0.01: sqrt(6 * 0.01 * 2 - 3e-4).
  EXPECT_NEAR(curvature_target_length(0.5, 0.01, 1e-3, 10), std::sqrt(0.12 - 3e-4), 1e-12);
  EXPECT_EQ(curvature_target_length(0.0, 0.01, 0.1, 2.0), 2.0);  // flat: the longest
  EXPECT_EQ(curvature_target_length(1e6, 0.01, 0.1, 2.0), 0.1);  // sharp: the shortest
  // Radius below the tolerance: sqrt(3) / kappa, continuous at kappa = 1 / eps.
  EXPECT_NEAR(curvature_target_length(200, 0.01, 1e-4, 2.0), std::sqrt(3.0) / 200, 1e-15);
  EXPECT_NEAR(curvature_target_length(100, 0.01, 1e-4, 2.0), std::sqrt(3.0) / 100, 1e-12);
}

TEST(Sizing, QuadricFitFindsSphereCurvature) {
  Mesh s = test::sphere(4);  // unit sphere: kappa = 1 everywhere
  const Domain d(s);
  for (double k : max_abs_curvature(d, 0)) EXPECT_NEAR(k, 1.0, 0.05);
  Mesh g = test::flat_grid(6);
  for (double k : max_abs_curvature(Domain(g))) EXPECT_NEAR(k, 0.0, 1e-9);
}

TEST(Sizing, FileFormatsAndErrors) {
  Mesh g = test::flat_grid(1);  // 4 vertices
  const Domain d(g);
  const auto text = write_temp("sizing_ok.txt", "# one per vertex\n0.5\n0.25\n\n1\n2e-1\n");
  EXPECT_EQ(SizingField::from_file(text, d).values(), (std::vector<double>{0.5, 0.25, 1, 0.2}));
  const auto json = write_temp(
      "sizing_ok.json", R"({"format": "dynremesh-sizing", "version": 1, "values": [1,2,3,4]})");
  EXPECT_EQ(SizingField::from_file(json, d).at_vertex(3), 4.0);
  const auto array = write_temp("sizing_array.json", "[1, 1, 1, 1]");
  EXPECT_EQ(SizingField::from_file(array, d).size(), 4u);

  const auto bad = write_temp("sizing_bad.txt", "0.5\n0.5\nabc\n0.5\n");
  EXPECT_EQ(test::error_of([&] { SizingField::from_file(bad, d); }),
            bad + ":3: expected one number, got 'abc'");
  const auto negative = write_temp("sizing_neg.txt", "0.5\n\n-1\n0.5\n");
  EXPECT_NE(test::error_of([&] { SizingField::from_file(negative, d); }).find(negative + ":3:"),
            std::string::npos);
  const auto few = write_temp("sizing_few.txt", "1\n1\n");
  EXPECT_EQ(test::error_of([&] { SizingField::from_file(few, d); }),
            few + ": 2 sizing values for a mesh of 4 vertices");
  const auto bad_json =
      write_temp("sizing_bad.json", R"({"format": "dynremesh-sizing", "values": [1, 2, "x", 4]})");
  EXPECT_NE(
      test::error_of([&] { SizingField::from_file(bad_json, d); }).find(bad_json + ": values[2]"),
      std::string::npos);
  EXPECT_NE(test::error_of([&] { SizingField::from_file("/nonexistent/s.txt", d); }), "");
}

TEST(Sizing, CliBadSizingFileExitsTwo) {
  const auto in = test::shared_mesh("kitten.off");
  const auto bad = write_temp("sizing_cli_bad.txt", "1\nx\n");
  auto [code, output] = test::run_cli("remesh " + in + " /tmp/sizing_cli_out.off --sizing-file " +
                                      bad + " --iterations 1");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find(bad + ":2:"), std::string::npos) << output;
  std::tie(code, output) =
      test::run_cli("remesh " + in + " /tmp/sizing_cli_out.off --sizing curvature");
  EXPECT_EQ(code, 2);
  EXPECT_NE(output.find("--tolerance"), std::string::npos) << output;
}

TEST(Sizing, UniformFieldIsBitIdenticalToNone) {
  Mesh d = test::grid(12, 1.0, [](double x, double y) { return 0.2 * std::sin(4 * x) * y; });
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.7 * Domain(d).mean_edge_length());
  const std::string plain = remesh_bytes(d, p, 4);
  p.sizing = std::make_shared<SizingField>(SizingField::uniform(Domain(d), p.targets.target()));
  EXPECT_EQ(remesh_bytes(d, p, 4), plain);
}

TEST(Sizing, WrongFieldSizeIsRefused) {
  Mesh d = test::flat_grid(3);
  RemeshParams p;
  p.targets = EdgeTargets::from_length(0.3);
  p.sizing = std::make_shared<SizingField>(std::vector<double>{1, 1, 1});
  EXPECT_NE(test::error_of([&] { Remesher r(d, p); }).find("sizing field has 3 values"),
            std::string::npos);
}

// The issue's target: on the bunny, each result vertex's mean incident edge length ranks like
// the curvature field's target length at its link point (Spearman's rho > 0.8).
TEST(Sizing, EdgeLengthFollowsCurvatureFieldOnBunny) {
  Mesh bunny = load_mesh(test::shared_mesh("bunny.off")).mesh;
  const Domain d(bunny);
  const double mean = d.mean_edge_length();
  auto field = std::make_shared<SizingField>(
      SizingField::curvature(d, kBunnyTolerance * mean, 1.0 * mean, 6.0 * mean));
  RemeshParams p;
  p.targets = EdgeTargets::from_length(field->median());
  p.sizing = field;
  Remesher r(bunny, p);
  Remesher::RunOptions run;
  run.max_iterations = 6;
  r.run(run);
  const Mesh& m = r.mesh();
  std::vector<double> measured, target;
  for (auto v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    double sum = 0;
    int n = 0;
    for (auto h : m.voh_range(v)) sum += m.calc_edge_length(h), ++n;
    measured.push_back(sum / n);
    target.push_back(field->at(d, r.link(v)));
  }
  const double rho = spearman(measured, target);
  std::printf("bunny curvature sizing: %zu vertices, Spearman rho = %.3f\n", measured.size(), rho);
  EXPECT_GT(rho, 0.8);
}
