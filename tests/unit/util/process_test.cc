// util::Process: a real child, its stdout line by line, its exit code, and
// an executable other than argv[0] (how `reproduce` runs this very build
// while the child keeps its name).
#include "util/process.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace rockex::util {
namespace {

using namespace std::chrono_literals;

TEST(Process, ReadsLinesAndTheExitCode) {
  Process p({"/bin/sh", "-c", "echo one; echo two; exit 3"});
  EXPECT_EQ(p.ReadLine(10s), std::optional<std::string>("one"));
  EXPECT_EQ(p.ReadLine(10s), std::optional<std::string>("two"));
  EXPECT_EQ(p.ReadLine(10s), std::nullopt);
  EXPECT_EQ(p.Wait(10s), std::optional<int>(3));
}

TEST(Process, AnExecutableOtherThanArgv0KeepsTheChildsName) {
  // The shell is executed; the child sees "rockex-named" as its $0.
  Process p({"/nonexistent/rockex-named", "-c", "echo \"$0\""}, {}, "", "/bin/sh");
  EXPECT_EQ(p.ReadLine(10s), std::optional<std::string>("/nonexistent/rockex-named"));
  EXPECT_EQ(p.Wait(10s), std::optional<int>(0));
  // Without it, argv[0] is what runs: here, nothing.
  EXPECT_THROW(Process({"/nonexistent/rockex-named"}), std::runtime_error);
  EXPECT_THROW(Process({}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::util
