// Where the CLI's binaries are: this rockex binary, and the rockex-<service>
// binaries installed beside it (or in a directory the user names). The one
// place the CLI asks the system where it runs from.
#pragma once

#include <filesystem>
#include <string>

namespace rockex::cli {

// This process's executable (/proc/self/exe, resolved); "rockex" when the
// system cannot say. While a rebuild has replaced the file this process runs
// from, the path it was started from (Linux names the old inode
// "<path> (deleted)"; the suffix is dropped), which now holds the new build.
std::filesystem::path SelfPath();

// What to execute to run this very build again: "/proc/self/exe" (the
// inode this process runs, even after a rebuild replaced or deleted its
// file), else SelfPath(). Give the child SelfPath() as argv[0]: its name
// picks its DDS Security identity (util/cli.h).
std::filesystem::path SelfExecutable();

// The binary of `service` (e.g. "rig_sim": rockex-rig_sim) in `bin_dir`, or
// beside this rockex when bin_dir is empty. The path need not exist.
std::filesystem::path ServiceBinary(const std::string& service, const std::string& bin_dir = "");

}  // namespace rockex::cli
