// cli::RigStack and cli::RigSession on a real simulated rig: rig_sim
// --small, arm_driver, mocap_bridge and a recorder as processes on a
// private DDS domain. Connect, reset and the new scene, a command completed
// and one refused, quiescing a moving arm, the episode's END as another
// reader sees it, and the recorder's summary once the stack stops. A few
// seconds (the small pit).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include "cli/rig_session.h"
#include "cli/rig_stack.h"
#include "dds/endpoint.h"
#include "dds/types.h"
#include "process.h"

namespace rockex::cli {
namespace {
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The next EpisodeEvent END of `episode`, or none within `timeout`.
std::optional<dds::Owned<rockex_EpisodeEvent>> NextEnd(dds::Reader<rockex_EpisodeEvent>& events, uint32_t episode,
                                                       std::chrono::seconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    events.WaitForData(100ms);
    for (auto& e : events.TakeValid(16)) {
      if (e->kind == rockex_EPISODE_END && e->episode == episode) return std::move(e);
    }
  }
  return std::nullopt;
}

class RigSessionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rockex_rig_session_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RigStackOptions StackOptions() const {
    RigStackOptions so;
    so.bin_dir = fs::path(test::BinPath("rockex-rig_sim")).parent_path().string();
    so.domain = test::TestDomain();
    so.rig = "session" + std::to_string(getpid());
    so.log_dir = (dir_ / "logs").string();
    so.log_level = "warn";
    so.spawn_model_server = false;
    so.estimator = false;
    so.optimizer = false;
    so.recorder = true;
    so.record_dir = (dir_ / "rec").string();
    so.small_pit = true;
    so.cache_dir = (dir_ / "soil-cache").string();
    return so;
  }

  fs::path dir_;
};

TEST_F(RigSessionTest, ResetsCommandsQuiescesAndEndsOnARealRig) {
  const RigStackOptions so = StackOptions();
  RigStack stack(so);
  stack.Start();
  dds::Participant p(test::TestDomain());
  RigSessionOptions o;
  o.source = "test";
  o.first_command_id = 5000;
  o.watch_scene = true;
  RigSession rig(p, so.rig, o);
  dds::Reader<rockex_EpisodeEvent> events(p, dds::RigPartition(so.rig), dds::profile::Status(16));
  ASSERT_TRUE(events.WaitForWriters(1, 30s));
  ASSERT_TRUE(rig.WaitForCommandReaders(2, 30s)) << "the arm driver and the recorder";
  ASSERT_TRUE(rig.WaitForEventReaders(2, 30s)) << "the recorder and this test";
  ASSERT_TRUE(rig.WaitForResetServer(30s));
  ASSERT_TRUE(rig.WaitForState(30s));

  // A reset, and the scene it made: BEGIN, bucket state and rock pose of it.
  ResetSpec spec;
  spec.episode = 7;
  spec.rock_id = "train_small";
  spec.seed = 42;
  const auto rep = rig.Reset(spec, 120s);
  ASSERT_TRUE(rep.ok()) << rep.error;
  EXPECT_EQ(rep.reply->status, rockex_SIM_RESET_OK) << rep.reply->error;
  ASSERT_TRUE(rig.AwaitScene(7, 30s));
  ASSERT_TRUE(rig.rock());
  ASSERT_TRUE(rig.state());
  EXPECT_NEAR((*rig.rock())->x_m, rep.reply->rock_x_m, 0.01) << "the rock where rig_sim put it";
  EXPECT_EQ((*rig.state())->mode, rockex_BUCKET_IDLE) << "the bucket at rest in the new scene";

  // A command, stamped on the rig clock, completes where it was sent.
  const double x0 = (*rig.state())->x_m;
  const int64_t t0 = (*rig.state())->stamp_ns;
  const uint64_t id = rig.Send(rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0, 1.0);
  EXPECT_EQ(id, 5000u);
  ASSERT_EQ(rig.Await(id, 60s), CommandResult::kCompleted);
  EXPECT_NEAR((*rig.state())->x_m, x0 + 0.01, 1e-3);
  EXPECT_GE((*rig.state())->stamp_ns - t0, 1'000'000'000) << "a 1 s step on the rig clock";

  // One the arm driver refuses, with its reason.
  std::string why;
  const uint64_t bad = rig.Send(rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0, 0.0);
  EXPECT_EQ(bad, id + 1);
  ASSERT_EQ(rig.Await(bad, 30s, &why), CommandResult::kRefused);
  EXPECT_NE(why.find("duration"), std::string::npos) << why;

  // A long move is under way; Quiesce ends the episode and brings the arm to rest.
  const uint64_t long_move = rig.Send(rockex_COMMAND_RELATIVE, 0.03, 0.0, 0.0, 8.0);
  const auto until = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < until &&
         !((*rig.state())->active_command_id == long_move && (*rig.state())->mode == rockex_BUCKET_MOVING)) {
    rig.Poll(100ms);
  }
  ASSERT_EQ((*rig.state())->mode, rockex_BUCKET_MOVING);
  ASSERT_TRUE(rig.Quiesce(7, why)) << why;
  EXPECT_EQ((*rig.state())->mode, rockex_BUCKET_IDLE);
  EXPECT_NE((*rig.state())->last_completed_command_id, long_move) << "stopped, not run to its end";
  const auto aborted = NextEnd(events, 7, 10s);
  ASSERT_TRUE(aborted);
  EXPECT_STREQ((*aborted)->outcome, "aborted");

  // An END with the episode's fields, stamped on the rig clock.
  const int64_t t_end = (*rig.state())->stamp_ns;
  rig.EndEpisode({7, t_end, "flat", "train_small", rep.reply->rock_length_m, 42}, "");
  rig.Flush(5s);
  const auto end = NextEnd(events, 7, 10s);
  ASSERT_TRUE(end);
  EXPECT_EQ((*end)->stamp_ns, t_end);
  EXPECT_STREQ((*end)->rock_id, "train_small");
  EXPECT_EQ((*end)->seed, 42u);
  EXPECT_STREQ((*end)->outcome, "");

  // The stack stops its recorder last and keeps what it said.
  EXPECT_EQ(stack.Dead(), "");
  stack.Stop();
  ASSERT_TRUE(stack.recorder_end());
  EXPECT_EQ(stack.recorder_end()->exit_code, 0);
  EXPECT_EQ(stack.recorder_end()->summary.rfind("summary messages=", 0), 0u) << stack.recorder_end()->summary;
  bool mcap = false;
  for (const auto& e : fs::directory_iterator(so.record_dir)) mcap = mcap || e.path().extension() == ".mcap";
  EXPECT_TRUE(mcap) << "no recording in " << so.record_dir;
}

// A binary that is not there is named, with the flag that fixes it.
TEST_F(RigSessionTest, AStackWithoutItsBinariesSaysWhichIsMissing) {
  RigStackOptions so = StackOptions();
  so.bin_dir = (dir_ / "no-such-bin").string();
  RigStack stack(so);
  try {
    stack.Start();
    FAIL() << "started without binaries";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot find " + so.bin_dir + "/rockex-recorder"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--bin-dir"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rockex::cli
