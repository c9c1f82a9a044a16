// Support for integration and system tests: child processes (util::Process),
// paths of built binaries, and a DDS domain private to the test process.
#pragma once

#include <string>

#include "util/process.h"

namespace rockex::test {

using util::Process;

// Path of a built binary: $ROCKEX_BIN/<name> (set by ctest), else build/bin.
std::string BinPath(const std::string& name);
// Path of a test helper binary next to the running test.
std::string TestBinPath(const std::string& name);
// A DDS domain id private to this test process (tests run in parallel).
int TestDomain();

}  // namespace rockex::test
