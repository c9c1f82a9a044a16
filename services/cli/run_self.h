// Running another `rockex` subcommand as a child process (the steps of
// `reproduce` and `learn`): this very binary, its stdout shown line by line
// with a prefix as it comes (the child's progress), its stderr to a log.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "util/cli.h"

namespace rockex::cli {

// Runs `rockex [common flags] ARGS...` to its end; its exit code (-1 when it
// did not exit). The common flags (--domain, --rig, --log-level,
// --dds-config) are passed on when `common` is given.
int RunSelf(const std::vector<std::string>& args, const util::CommonOptions* common, const std::string& prefix,
            const std::filesystem::path& stderr_path);

}  // namespace rockex::cli
