// `rockex version`: what this build is.
#include <iostream>

#include "cli/command.h"

namespace {
const rockex::cli::Registrar kVersion{
    "version", "print the rockex version", [](CLI::App&, const rockex::util::CommonOptions&) {
      return [] {
        std::cout << "rockex " << ROCKEX_VERSION << "\n";
        return 0;
      };
    }};
}  // namespace
