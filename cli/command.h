#pragma once
// Subcommands register themselves here, so adding a command touches only its own file.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace dynremesh::cli {

// setup() adds the subcommand to the app and installs its callback. A callback signals bad input
// by throwing dynremesh::InputError (exit 2); it returns normally on success (exit 0).
struct Command {
  std::string name;
  std::function<void(CLI::App&)> setup;
};

std::vector<Command>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::function<void(CLI::App&)> setup) {
    command_registry().push_back({std::move(name), std::move(setup)});
  }
};

}  // namespace dynremesh::cli
