#include "cli/self_path.h"

namespace rockex::cli {

namespace fs = std::filesystem;

fs::path SelfPath() {
  std::error_code ec;
  fs::path p = fs::canonical("/proc/self/exe", ec);
  return ec ? fs::path("rockex") : p;
}

fs::path ServiceBinary(const std::string& service, const std::string& bin_dir) {
  const fs::path dir = bin_dir.empty() ? SelfPath().parent_path() : fs::path(bin_dir);
  return dir / ("rockex-" + service);
}

}  // namespace rockex::cli
