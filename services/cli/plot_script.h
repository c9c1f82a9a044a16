// Finding and running the matplotlib scripts in services/cli/plots/ that turn
// a command's CSVs into PNGs. Plotting is best effort: the CSVs are the
// result, a missing python3/matplotlib or script is a warning, not a failure.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace rockex::cli {

// services/cli/plots/<name>: looked up under $ROCKEX_SOURCE, next to the
// executable (<bin>/plots, <bin>/../share/rockex/plots), and in the source
// tree a build directory records. Empty when not found.
std::filesystem::path FindPlotScript(const std::string& name);

// Runs /usr/bin/python3 <script> <args...>. Returns true when it exited 0;
// otherwise prints one line on stderr prefixed with `who` saying why.
bool RunPlotScript(const std::string& who, const std::string& name, const std::vector<std::string>& args);

}  // namespace rockex::cli
