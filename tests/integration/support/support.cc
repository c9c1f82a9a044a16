#include "process.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <stdexcept>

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

namespace {

// Takes domain `id` for this process: true when its lock file was free. The
// descriptor stays open on purpose (the lock lives as long as it does) and
// is inherited by children, so services a killed test left behind keep
// their domain until they exit.
bool Lease(int id) {
  const std::string path = "/tmp/rockex-test-domain-" + std::to_string(id) + ".lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT, 0666);
  if (fd < 0) return false;
  fchmod(fd, 0666);  // another user's run must be able to lock it too (umask)
  if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
    close(fd);
    return false;
  }
  return true;
}

}  // namespace

int TestDomain(int n) {
  static std::mutex mu;
  static std::vector<int> leased;
  std::lock_guard lock(mu);
  int first = kFirstTestDomain, last = kLastTestDomain;
  if (const char* range = std::getenv("ROCKEX_TEST_DOMAINS"); range != nullptr && *range != '\0') {
    if (std::sscanf(range, "%d-%d", &first, &last) != 2 || first < kFirstTestDomain || last > kLastTestDomain ||
        first > last) {
      throw std::runtime_error(std::string("TestDomain: ROCKEX_TEST_DOMAINS must be LO-HI within 1-230, not ") + range);
    }
  }
  const int pool = last - first + 1;
  // Start where the pid points, so parallel runs rarely try the same ids.
  int next = static_cast<int>(getpid() % pool);
  while (static_cast<int>(leased.size()) <= n) {
    bool found = false;
    for (int tried = 0; tried < pool && !found; ++tried, next = (next + 1) % pool) {
      const int id = first + next;
      if (std::find(leased.begin(), leased.end(), id) != leased.end()) continue;
      if (Lease(id)) {
        leased.push_back(id);
        found = true;
      }
    }
    if (!found) throw std::runtime_error("TestDomain: every DDS domain id is taken by another test run");
  }
  return leased[static_cast<std::size_t>(n)];
}

int TestDomain() { return TestDomain(0); }

}  // namespace rockex::test
