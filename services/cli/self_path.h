// Where the CLI's binaries are: this rockex binary, and the rockex-<service>
// binaries installed beside it (or in a directory the user names). The one
// place the CLI asks the system where it runs from.
#pragma once

#include <filesystem>
#include <string>

namespace rockex::cli {

// This process's executable (/proc/self/exe, resolved); "rockex" when the
// system cannot say.
std::filesystem::path SelfPath();

// The binary of `service` (e.g. "rig_sim": rockex-rig_sim) in `bin_dir`, or
// beside this rockex when bin_dir is empty. The path need not exist.
std::filesystem::path ServiceBinary(const std::string& service, const std::string& bin_dir = "");

}  // namespace rockex::cli
