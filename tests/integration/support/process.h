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
// A DDS domain id private to this test process: the first call takes a free
// id of kFirstTestDomain..kLastTestDomain by an exclusive lock (flock) on
// /tmp/rockex-test-domain-<id>.lock, held until the process and every child
// it started (they inherit the lock) have exited. Two test runs on one
// machine, from any checkout, therefore never share a domain. Processes
// that do not take the lock (a demo, a long campaign by hand) can still sit
// on an id: ROCKEX_TEST_DOMAINS="LO-HI" narrows the pool to avoid them.
// Throws std::runtime_error when every id is taken or the variable is bad.
int TestDomain();
// The n-th domain private to this process (n = 0 is TestDomain()), for a
// test that needs a second, separate DDS world.
int TestDomain(int n);
inline constexpr int kFirstTestDomain = 1;
inline constexpr int kLastTestDomain = 230;  // Cyclone's default port mapping ends at 232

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
