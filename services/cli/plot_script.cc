// Plot script lookup (see plot_script.h).
#include "cli/plot_script.h"

#include "cli/self_path.h"

#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <iostream>

namespace rockex::cli {

namespace fs = std::filesystem;

fs::path FindPlotScript(const std::string& name) {
  const fs::path rel = fs::path("services") / "cli" / "plots" / name;
  std::vector<fs::path> candidates;
  if (const char* src = std::getenv("ROCKEX_SOURCE"); src != nullptr && *src != '\0') candidates.push_back(fs::path(src) / rel);
  std::error_code ec;
  if (const fs::path exe = SelfPath(); exe.has_parent_path()) {
    const fs::path dir = exe.parent_path();  // <build>/bin
    candidates.push_back(dir / "plots" / name);
    candidates.push_back(dir / ".." / "share" / "rockex" / "plots" / name);
    for (fs::path up = dir; !up.empty() && up != up.root_path(); up = up.parent_path()) {
      candidates.push_back(up / rel);
      // A build tree records its source directory.
      std::ifstream cache(up / "CMakeCache.txt");
      for (std::string line; std::getline(cache, line);) {
        if (line.rfind("CMAKE_HOME_DIRECTORY:INTERNAL=", 0) == 0) candidates.push_back(fs::path(line.substr(30)) / rel);
      }
    }
  }
  for (const auto& c : candidates) {
    if (fs::exists(c, ec)) return c;
  }
  return {};
}

namespace {
std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}
}  // namespace

bool RunPlotScript(const std::string& who, const std::string& name, const std::vector<std::string>& args) {
  const fs::path script = FindPlotScript(name);
  if (script.empty()) {
    std::cerr << who << ": plot script services/cli/plots/" << name << " not found (set ROCKEX_SOURCE); CSVs written, no PNGs\n";
    return false;
  }
  if (access("/usr/bin/python3", X_OK) != 0) {
    std::cerr << who << ": /usr/bin/python3 not found; CSVs written, no PNGs\n";
    return false;
  }
  std::string cmd = "/usr/bin/python3 " + ShellQuote(script.string());
  for (const auto& a : args) cmd += " " + ShellQuote(a);
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    std::cerr << who << ": plotting failed (exit " << rc << "; matplotlib missing?); CSVs written, no PNGs\n";
    return false;
  }
  return true;
}

}  // namespace rockex::cli
