#include "process.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

namespace rockex::test {

std::string BinPath(const std::string& name) {
  const char* bin = std::getenv("ROCKEX_BIN");
  if (bin != nullptr) return std::string(bin) + "/" + name;
  return (std::filesystem::current_path() / "bin" / name).string();
}

std::string TestBinPath(const std::string& name) {
  return (std::filesystem::canonical("/proc/self/exe").parent_path() / name).string();
}

std::vector<std::string> RunCommand(const std::vector<std::string>& argv, std::chrono::seconds timeout, int& rc) {
  Process p(argv);
  auto lines = p.ReadAll(std::chrono::duration_cast<std::chrono::milliseconds>(timeout));
  const auto status = p.Wait(std::chrono::seconds(30));
  rc = status ? *status : -1;
  return lines;
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::string JoinLines(const std::vector<std::string>& lines) {
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  return all;
}

int TestDomain() {
  // Domains 1..200, from the pid: parallel ctest runs do not hear each other.
  return 1 + static_cast<int>(getpid() % 200);
}

}  // namespace rockex::test
