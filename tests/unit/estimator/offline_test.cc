// The estimator over a recording: an MCAP file of Cyclone-serialised rig
// samples (as the recorder writes them) gives the same estimates as the
// live event sequence, with the late mocap frame matched by its stamp;
// samples are decoded by dds::DecodeCdr, a malformed one is skipped.
#include "estimator/offline.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "recording/mcap_writer.h"
#include "unit/estimator/local_cdr.h"
#include "unit/estimator/still_rock.h"

namespace rockex::estimator {
namespace {

constexpr uint64_t kMs = 1'000'000;

TEST(EstimateRecording, ReplaysARecordedEpisode) {
  testing::LocalCdr cdr;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("rockex_offline_" + std::to_string(getpid()) + ".mcap")).string();
  {
    recording::McapWriter w(path);
    auto channel = [&](const char* topic, const char* type) {
      const uint16_t s = w.AddSchema({0, type, "omgidl", "// test"});
      return w.AddChannel({0, s, std::string("rig/t1/") + topic, "cdr", {}});
    };
    const uint16_t pose_ch = channel("RockPose", "rockex::RockPose");
    const uint16_t bucket_ch = channel("BucketState", "rockex::BucketState");
    const uint16_t cmd_ch = channel("BucketCommand", "rockex::BucketCommand");
    uint32_t seq = 0;
    auto bucket = [&](uint64_t log_ns, int64_t stamp_ns, double x, uint64_t completed) {
      rockex_BucketState b{};
      b.stamp_ns = stamp_ns;
      b.x_m = x;
      b.last_completed_command_id = completed;
      w.Write(bucket_ch, ++seq, log_ns, log_ns, cdr.Serialise(b));
    };
    auto pose = [&](uint64_t log_ns, int64_t stamp_ns, double x) {
      rockex_RockPose p{};
      p.body_id = 1;
      p.stamp_ns = stamp_ns;
      p.x_m = x;
      p.z_m = 0.01;
      p.theta_rad = 0.1;
      p.tracking_valid = true;
      w.Write(pose_ch, ++seq, log_ns, log_ns, cdr.Serialise(p));
    };
    auto command = [&](uint64_t log_ns, uint64_t id, rockex_CommandKind kind, double dx) {
      rockex_BucketCommand c{};
      c.command_id = id;
      c.kind = kind;
      c.dx_m = dx;
      c.duration_s = 1.0;
      std::strcpy(c.source, "optimizer");
      w.Write(cmd_ch, ++seq, log_ns, log_ns, cdr.Serialise(c));
    };
    bucket(10 * kMs, 0, 0.30, 0);
    command(20 * kMs, 1, rockex_COMMAND_STOP, 0.0);
    bucket(30 * kMs, 1000 * kMs, 0.30, 1);
    pose(40 * kMs, 1000 * kMs, 0.50);
    pose(990 * kMs, 1990 * kMs, 0.50);  // before the step end
    command(1000 * kMs, 2, rockex_COMMAND_RELATIVE, 0.02);
    bucket(2000 * kMs, 2000 * kMs, 0.32, 2);
    pose(2030 * kMs, 2000 * kMs, 0.51);  // the step-end frame, logged 30 ms late
    w.Close();
  }
  testing::StillRock model;
  EstimatorCore core(model, testing::StillRockConfig());
  std::vector<rig::RockEstimate> got;
  const OfflineStats stats = EstimateRecording(path, core, [&](const rig::RockEstimate& e) { got.push_back(e); });
  std::filesystem::remove(path);
  EXPECT_EQ(stats.messages, 8u);
  EXPECT_EQ(stats.undecodable, 0u);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].command_id, 1u);
  EXPECT_NEAR(got[0].mean(0), 0.2, 1e-12);
  EXPECT_EQ(got[1].command_id, 2u);
  EXPECT_EQ(got[1].stamp_ns, static_cast<int64_t>(2000 * kMs));
  EXPECT_NEAR(got[1].innovation(0), 0.01, 1e-9);  // predicted 0.18, measured 0.19
  EXPECT_TRUE(got[1].updated);
}

TEST(EstimateRecording, ReportsEpisodesAndSkipsUndecodableSamples) {
  testing::LocalCdr cdr;
  const std::string path =
      (std::filesystem::temp_directory_path() / ("rockex_offline_bad_" + std::to_string(getpid()) + ".mcap")).string();
  {
    recording::McapWriter w(path);
    const uint16_t s_ev = w.AddSchema({0, "rockex::EpisodeEvent", "omgidl", "// test"});
    const uint16_t ev_ch = w.AddChannel({0, s_ev, "rig/t1/EpisodeEvent", "cdr", {}});
    const uint16_t s_pose = w.AddSchema({0, "rockex::RockPose", "omgidl", "// test"});
    const uint16_t pose_ch = w.AddChannel({0, s_pose, "rig/t1/RockPose", "cdr", {}});
    rockex_EpisodeEvent ev{};
    ev.episode = 7;
    ev.kind = rockex_EPISODE_BEGIN;
    std::strcpy(ev.scenario, "flat");
    std::strcpy(ev.rock_id, "train_large");
    ev.rock_length_m = 0.18;
    w.Write(ev_ch, 1, 1 * kMs, 1 * kMs, cdr.Serialise(ev));
    w.Write(ev_ch, 2, 2 * kMs, 2 * kMs, cdr.Serialise(ev));  // a transient-local repeat
    rockex_RockPose pose{};
    pose.tracking_valid = true;
    std::vector<uint8_t> bytes = cdr.Serialise(pose);
    w.Write(pose_ch, 3, 3 * kMs, 3 * kMs, std::vector<uint8_t>(bytes.begin(), bytes.end() - 9));  // truncated
    std::vector<uint8_t> unknown = bytes;
    unknown[0] = 0x7f;  // no such encapsulation
    w.Write(pose_ch, 4, 4 * kMs, 4 * kMs, unknown);
    w.Write(pose_ch, 5, 5 * kMs, 5 * kMs, std::vector<uint8_t>(bytes.begin(), bytes.begin() + 2));
    w.Write(pose_ch, 6, 6 * kMs, 6 * kMs, bytes);
    w.Close();
  }
  testing::StillRock model;
  EstimatorCore core(model, testing::StillRockConfig());
  const OfflineStats stats = EstimateRecording(path, core, {});
  std::filesystem::remove(path);
  EXPECT_EQ(stats.messages, 6u);
  EXPECT_EQ(stats.undecodable, 3u);
  ASSERT_EQ(stats.episodes.size(), 1u);
  EXPECT_EQ(stats.episodes[0].episode, 7u);
  EXPECT_EQ(stats.episodes[0].rock_id, "train_large");
  EXPECT_EQ(stats.episodes[0].rock_length_m, 0.18);
  EXPECT_EQ(stats.episodes[0].scenario, "flat");
  EXPECT_EQ(core.episode(), 7u);
}

TEST(EstimateRecording, MissingFileThrows) {
  testing::StillRock model;
  EstimatorCore core(model, testing::StillRockConfig());
  EXPECT_ANY_THROW(EstimateRecording("/nonexistent/x.mcap", core, {}));
}

}  // namespace
}  // namespace rockex::estimator
