#include "cli/self_path.h"

namespace rockex::cli {

namespace fs = std::filesystem;

fs::path SelfPath() {
  std::error_code ec;
  std::string p = fs::read_symlink("/proc/self/exe", ec).string();
  if (ec || p.empty()) return "rockex";
  const std::string deleted = " (deleted)";
  if (p.size() > deleted.size() && p.compare(p.size() - deleted.size(), deleted.size(), deleted) == 0) {
    p.resize(p.size() - deleted.size());
  }
  return p;
}

fs::path SelfExecutable() {
  std::error_code ec;
  return fs::exists("/proc/self/exe", ec) ? fs::path("/proc/self/exe") : SelfPath();
}

fs::path ServiceBinary(const std::string& service, const std::string& bin_dir) {
  const fs::path dir = bin_dir.empty() ? SelfPath().parent_path() : fs::path(bin_dir);
  return dir / ("rockex-" + service);
}

}  // namespace rockex::cli
