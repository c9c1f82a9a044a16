// Support for integration and system tests: child processes (util::Process),
// paths of built binaries, and a DDS domain private to the test process.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "util/csv.h"
#include "util/process.h"

namespace rockex::test {

using util::Process;

// Path of a built binary: $ROCKEX_BIN/<name> (set by ctest), else build/bin.
std::string BinPath(const std::string& name);
// Path of a test helper binary next to the running test.
std::string TestBinPath(const std::string& name);
// A DDS domain id private to this test process (tests run in parallel).
int TestDomain();

// Runs argv to its end (at most `timeout`, then 30 s to exit); its stdout
// lines, and its exit code in `rc` (-1 when it did not exit).
std::vector<std::string> RunCommand(const std::vector<std::string>& argv, std::chrono::seconds timeout, int& rc);
// One CSV line's cells (util/csv.h).
using util::SplitCsvLine;
// The lines joined with '\n', for failure messages.
std::string JoinLines(const std::vector<std::string>& lines);
// A whole file's bytes ("" when it cannot be read).
std::string ReadFile(const std::string& path);

}  // namespace rockex::test
