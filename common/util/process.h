// Child processes: spawn a real binary, read its stdout line by line, send
// it signals, wait with a timeout. The destructor kills what is still
// running, so a failing test or an aborted campaign leaves nothing behind.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace rockex::util {

class Process {
 public:
  // argv[0] is a path; stdout is captured, stderr goes to `stderr_path` (or
  // is inherited when empty). Extra environment entries "K=V" are added.
  // `executable`, when given, is the file executed instead of argv[0] (which
  // the child still sees as its name): "/proc/self/exe" runs this build.
  explicit Process(std::vector<std::string> argv, std::vector<std::string> env = {},
                   const std::string& stderr_path = "", const std::string& executable = "");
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
  // Closes our end of the child's stdout (a child that keeps writing gets SIGPIPE).
  void CloseStdout();

 private:
  pid_t pid_ = -1;
  int out_fd_ = -1;
  std::string buffer_;
  bool eof_ = false;
  std::optional<int> exit_code_;
};

}  // namespace rockex::util
