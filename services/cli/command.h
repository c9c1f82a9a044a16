// How a `rockex` subcommand plugs into the CLI: each cmd_*.cc defines a
// static Registrar; main() builds the app from every registered command.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "util/cli.h"

namespace rockex::cli {

// `setup` adds the subcommand's own flags to `sub` and returns the function
// that runs it (its return value is the process exit code). The common
// options (--domain, --rig, --log-level, --dds-config) are already parsed
// into `common` when the run function is called.
using RunFn = std::function<int()>;
using SetupFn = std::function<RunFn(CLI::App& sub, const util::CommonOptions& common)>;

struct Command {
  std::string name;
  std::string description;
  SetupFn setup;
};

std::vector<Command>& Registry();

struct Registrar {
  Registrar(std::string name, std::string description, SetupFn setup) {
    Registry().push_back({std::move(name), std::move(description), std::move(setup)});
  }
};

}  // namespace rockex::cli
