// SelfPath and SelfExecutable while the running binary's file is gone (a
// rebuild replaced it): the path it was started from, without Linux's
// " (deleted)", and an executable that still runs this build. The test runs
// a copy of itself that deletes its own file and reports both.
#include "cli/self_path.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include <unistd.h>

#include "util/process.h"

namespace rockex::cli {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(SelfPath, IsThisBinary) {
  EXPECT_EQ(SelfPath(), fs::canonical("/proc/self/exe"));
  EXPECT_EQ(ServiceBinary("rig_sim").parent_path(), SelfPath().parent_path());
  EXPECT_EQ(ServiceBinary("rig_sim", "/opt/x"), fs::path("/opt/x/rockex-rig_sim"));
}

// In the child (ROCKEX_SELF_PATH_CHILD set): delete our own file, then say
// what SelfPath and SelfExecutable are, and whether the latter runs.
TEST(SelfPath, ChildReport) {
  if (std::getenv("ROCKEX_SELF_PATH_CHILD") == nullptr) GTEST_SKIP() << "run by SurvivesTheDeletionOfItsFile";
  const fs::path before = SelfPath();
  fs::remove(before);
  std::cout << "path " << SelfPath().string() << "\n";
  std::cout << "exe " << SelfExecutable().string() << "\n";
  // The deleted build, run again by SelfExecutable, under our name.
  util::Process again({SelfPath().string(), "--gtest_list_tests", "--gtest_filter=SelfPath.IsThisBinary"}, {}, "",
                      SelfExecutable().string());
  bool listed = false;
  for (const auto& l : again.ReadAll(20s)) listed = listed || l.find("IsThisBinary") != std::string::npos;
  std::cout << "rerun " << (listed && again.Wait(10s) == 0 ? "ok" : "failed") << std::endl;
}

TEST(SelfPath, SurvivesTheDeletionOfItsFile) {
  const fs::path dir = fs::temp_directory_path() / ("rockex-self-path-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path copy = dir / "rockex-copy";
  fs::copy_file(fs::canonical("/proc/self/exe"), copy, fs::copy_options::overwrite_existing);
  util::Process child({copy.string(), "--gtest_filter=SelfPath.ChildReport"}, {"ROCKEX_SELF_PATH_CHILD=1"});
  std::string path, exe, rerun;
  for (const auto& l : child.ReadAll(60s)) {
    if (l.rfind("path ", 0) == 0) path = l.substr(5);
    if (l.rfind("exe ", 0) == 0) exe = l.substr(4);
    if (l.rfind("rerun ", 0) == 0) rerun = l.substr(6);
  }
  EXPECT_EQ(child.Wait(20s), std::optional<int>(0));
  EXPECT_FALSE(fs::exists(copy)) << "the child did not delete its file";
  EXPECT_EQ(path, copy.string()) << "not the started path, or the ' (deleted)' suffix left on";
  EXPECT_EQ(exe, "/proc/self/exe");
  EXPECT_EQ(rerun, "ok") << "SelfExecutable did not run the deleted build";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex::cli
