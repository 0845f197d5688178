#pragma once
// The session parameters of `dynremesh-client remesh` and `job`: the same flags as `dynremesh
// remesh` (targets, --features, --feature-angle, --sizing..., --region-ball) and --active-set,
// turned into a v1::SessionParams. Files named by the flags (a skeleton sidecar, a sizing file) are
// read against the input mesh loaded here, so their errors name the file and line as `dynremesh
// remesh` does, before anything is uploaded.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/number_list.h"
#include "dynremesh/v1/remesh.pb.h"

namespace dynremesh::client {

struct RemeshFlags {
  std::optional<double> target_edge, target_edge_rel, eps_min, eps_max;
  std::uint32_t iterations = 10;
  bool repair = false;
  std::string features = "auto";
  double feature_angle = 40;
  std::string sizing, sizing_file;
  std::optional<double> tolerance, min_edge, max_edge;
  std::string region_ball;
  std::string active_set = "default";  // default, on or off (SessionParams.active_set)
};

// Registers the flags above on a subcommand.
void add_remesh_flags(CLI::App* sub, RemeshFlags& f);

// The parameters for uploading `input`. Throws InputError naming the flag or file.
v1::SessionParams session_params(const std::string& input, const RemeshFlags& f);

using dynremesh::parse_numbers;  // core/number_list.h

// The input's format from its extension (lower case; .drc is "draco").
std::string format_of(const std::string& path);

}  // namespace dynremesh::client
