// `dynremesh convert IN OUT`: load with the input policy, write in the format of OUT's extension.
#include <spdlog/spdlog.h>

#include <memory>

#include "cli/command.h"
#include "core/io.h"

namespace dynremesh::cli {
namespace {

struct ConvertOptions {
  std::string input;
  std::string output;
  bool repair = false;
  bool binary = false;
  std::size_t max_faces = LoadOptions{}.max_faces;
};

void setup_convert(CLI::App& app) {
  auto options = std::make_shared<ConvertOptions>();
  CLI::App* sub = app.add_subcommand(
      "convert", "Convert a mesh between formats (read obj/off/ply/stl, write obj/off/ply)");
  sub->add_option("input", options->input, "Input mesh file")->required();
  sub->add_option("output", options->output, "Output mesh file (.obj, .off or .ply)")->required();
  sub->add_flag("--repair", options->repair, "Repair the input instead of refusing it");
  sub->add_flag("--binary", options->binary, "Write binary (little-endian) PLY");
  sub->add_option("--max-faces", options->max_faces, "Refuse inputs with more faces than this")
      ->check(CLI::PositiveNumber);
  sub->callback([options] {
    const LoadedMesh loaded = load_mesh(options->input, {options->repair, options->max_faces});
    write_mesh(loaded.mesh, options->output, WriteOptions{options->binary});
    spdlog::info("wrote {} ({} vertices, {} faces)", options->output, loaded.report.vertices,
                 loaded.report.faces);
  });
}

const CommandRegistrar registrar{"convert", setup_convert};

}  // namespace
}  // namespace dynremesh::cli
