// `dynremesh info FILE`: load a mesh with the input policy and print its validation report.
#include <iostream>
#include <memory>

#include "cli/command.h"
#include "core/io.h"

namespace dynremesh::cli {
namespace {

struct InfoOptions {
  std::string file;
  bool json = false;
  bool repair = false;
  std::size_t max_faces = LoadOptions{}.max_faces;
};

void setup_info(CLI::App& app) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* sub = app.add_subcommand(
      "info", "Load a mesh (obj, off, ply, stl), validate it and print the report");
  sub->add_option("file", options->file, "Mesh file")->required();
  sub->add_flag("--json", options->json, "Print the report as JSON");
  sub->add_flag("--repair", options->repair,
                "Drop faces that are non-manifold, flipped or out of range, and split "
                "non-manifold vertices, instead of refusing the file");
  sub->add_option("--max-faces", options->max_faces, "Refuse inputs with more faces than this")
      ->check(CLI::PositiveNumber);
  sub->callback([options] {
    const LoadedMesh loaded = load_mesh(options->file, {options->repair, options->max_faces});
    if (options->json)
      std::cout << loaded.report.to_json().dump(2) << "\n";
    else
      std::cout << loaded.report.summary();
  });
}

const CommandRegistrar registrar{"info", setup_info};

}  // namespace
}  // namespace dynremesh::cli
