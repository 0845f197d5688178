// `dynremesh sample OUT`: writes the bundled sample part (an L-shaped bracket made in code).
#include <memory>

#include "cli/command.h"
#include "core/io.h"
#include "core/sample_part.h"

namespace dynremesh::cli {
namespace {

void setup_sample(CLI::App& app) {
  auto out = std::make_shared<std::string>();
  auto segments = std::make_shared<int>(4);
  CLI::App* sub = app.add_subcommand("sample", "Write the sample CAD part (an L bracket) to OUT");
  sub->add_option("output", *out, "Output mesh (obj, off, ply)")->required();
  sub->add_option("--segments", *segments, "Side subdivisions along the extrusion")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  sub->callback([out, segments] { write_mesh(make_bracket(*segments), *out); });
}

const CommandRegistrar registrar{"sample", setup_sample};

}  // namespace
}  // namespace dynremesh::cli
