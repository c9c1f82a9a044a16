#include "process.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

namespace rockex::test {

std::string BinPath(const std::string& name) {
  const char* bin = std::getenv("ROCKEX_BIN");
  if (bin != nullptr) return std::string(bin) + "/" + name;
  return (std::filesystem::current_path() / "bin" / name).string();
}

std::string TestBinPath(const std::string& name) {
  return (std::filesystem::canonical("/proc/self/exe").parent_path() / name).string();
}

int TestDomain() {
  // Domains 1..200, from the pid: parallel ctest runs do not hear each other.
  return 1 + static_cast<int>(getpid() % 200);
}

}  // namespace rockex::test
