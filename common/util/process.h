// Child processes for integration tests: spawn a real binary, read its
// stdout line by line, send it signals, wait with a timeout. The destructor
// kills what is still running, so a failing test leaves nothing behind.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace rockex::test {

class Process {
 public:
  // argv[0] is a path; stdout is captured, stderr goes to `stderr_path` (or
  // is inherited when empty). Extra environment entries "K=V" are added.
  explicit Process(std::vector<std::string> argv, std::vector<std::string> env = {},
                   const std::string& stderr_path = "");
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  // Next stdout line (without '\n'), or nullopt on timeout or EOF.
  std::optional<std::string> ReadLine(std::chrono::milliseconds timeout);
  // Waits for a line containing `needle`; returns it.
  std::optional<std::string> WaitFor(const std::string& needle, std::chrono::milliseconds timeout);
  // Everything until EOF (or timeout).
  std::vector<std::string> ReadAll(std::chrono::milliseconds timeout);
  void Signal(int sig);
  // Exit code (128+signal when killed), or nullopt if still running at timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  bool Running();

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string buffer_;
  bool eof_ = false;
  std::optional<int> exit_code_;
};

// Path of a built binary: $ROCKEX_BIN/<name> (set by ctest), else build/bin.
std::string BinPath(const std::string& name);
// Path of a test helper binary next to the running test.
std::string TestBinPath(const std::string& name);
// A DDS domain id private to this test process (tests run in parallel).
int TestDomain();

}  // namespace rockex::test
