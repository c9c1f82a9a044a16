// TestDomain leases: an id held by this process cannot be taken by another
// (its lock file is locked), and the ids of one process are distinct.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <string>

#include "process.h"

namespace rockex::test {
namespace {

// True when someone else could lock domain `id` now (a fresh open file
// description conflicts with ours even inside this process).
bool Free(int id) {
  const std::string path = "/tmp/rockex-test-domain-" + std::to_string(id) + ".lock";
  const int fd = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd < 0) return false;
  const bool free = flock(fd, LOCK_EX | LOCK_NB) == 0;
  close(fd);
  return free;
}

TEST(TestDomain, IsStableInRangeAndLockedAgainstOtherRuns) {
  const int d = TestDomain();
  EXPECT_EQ(TestDomain(), d);
  EXPECT_EQ(TestDomain(0), d);
  EXPECT_GE(d, kFirstTestDomain);
  EXPECT_LE(d, kLastTestDomain);
  EXPECT_FALSE(Free(d)) << "domain " << d << " is not locked";
}

TEST(TestDomain, ASecondDomainIsAnotherLockedId) {
  const int a = TestDomain(0), b = TestDomain(1);
  EXPECT_NE(a, b);
  EXPECT_EQ(TestDomain(1), b);
  EXPECT_FALSE(Free(b));
}

}  // namespace
}  // namespace rockex::test
