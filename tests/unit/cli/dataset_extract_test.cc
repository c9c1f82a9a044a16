// Dataset extraction from a synthetic recording: known poses give known rows
// (xi at the step start, y = change of the rock's position relative to the
// bucket); lost tracking, missing poses, refused, incomplete and ABSOLUTE
// commands give no row and are counted.
#include "cli/dataset_extract.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "dds/sample.h"
#include "recording/mcap_writer.h"
#include "unit/recorder/test_cdr.h"

namespace rockex::cli {
namespace {

namespace fs = std::filesystem;
using recorder::test::EncodeCdr;  // tests/unit/recorder/test_cdr.h, shared with the recorder's tests

class SyntheticRecording {
 public:
  explicit SyntheticRecording(const std::string& path) : w_(path) {
    for (const char* t : {"RockPose", "BucketState", "BucketCommand", "EpisodeEvent", "GroundTruth"}) {
      recording::Channel c;
      c.topic = std::string("/rig1/") + t;
      c.message_encoding = "cdr";
      c.metadata = {{"dds_topic", t}};
      ids_[t] = w_.AddChannel(c);
    }
  }
  template <class T>
  void Put(const char* topic, const T& sample) {
    const auto bytes = EncodeCdr(sample);
    w_.Write(ids_.at(topic), ++seq_, ++log_ns_, 0, bytes);
  }
  void Pose(int64_t t_ns, double x, double z, double th, bool valid = true) {
    rockex_RockPose p{};
    p.body_id = 1;
    p.stamp_ns = t_ns;
    p.x_m = x;
    p.z_m = z;
    p.theta_rad = th;
    p.tracking_valid = valid;
    Put("RockPose", p);
  }
  void State(int64_t t_ns, double x, double z, double th, uint64_t active, uint64_t done, uint64_t rejected) {
    rockex_BucketState s{};
    s.stamp_ns = t_ns;
    s.x_m = x;
    s.z_m = z;
    s.theta_rad = th;
    s.active_command_id = active;
    s.last_completed_command_id = done;
    s.last_rejected_command_id = rejected;
    Put("BucketState", s);
  }
  void Command(uint64_t id, rockex_CommandKind kind, double dx, double dz, double dth) {
    rockex_BucketCommand c{};
    c.command_id = id;
    c.kind = kind;
    c.dx_m = dx;
    c.dz_m = dz;
    c.dtheta_rad = dth;
    c.duration_s = 1.0;
    dds::CopyString(c.source, "collect");
    Put("BucketCommand", c);
  }
  void Begin(uint32_t episode, const char* rock, double length, int64_t stamp_ns = 0) {
    rockex_EpisodeEvent e{};
    e.episode = episode;
    e.kind = rockex_EPISODE_BEGIN;
    e.stamp_ns = stamp_ns;
    dds::CopyString(e.rock_id, rock);
    e.rock_length_m = length;
    Put("EpisodeEvent", e);
  }
  void Close() { w_.Close(); }

 private:
  recording::McapWriter w_;
  std::map<std::string, uint16_t> ids_;
  uint32_t seq_ = 0;
  uint64_t log_ns_ = 0;
};

constexpr int64_t kS = 1'000'000'000;

TEST(DatasetExtract, KnownPosesGiveKnownRowsAndLeftOutStepsAreCounted) {
  const fs::path path = fs::temp_directory_path() / ("dataset_extract_test_" + std::to_string(::getpid()) + ".mcap");
  {
    SyntheticRecording r(path.string());
    r.Begin(5, "train_small", 0.10);
    r.State(1 * kS, 0.20, 0.10, 0.00, 0, 0, 0);
    r.Pose(1 * kS - 2'000'000, 0.70, 0.70, 0.7);  // farther from t0 than the next one
    r.Pose(1 * kS, 0.50, 0.12, 0.10);
    // Step 10: completes at 2 s.
    r.Command(10, rockex_COMMAND_RELATIVE, 0.02, 0.01, 0.05);
    r.State(1 * kS, 0.20, 0.10, 0.00, 10, 0, 0);
    r.Pose(1 * kS + kS / 2, 0.505, 0.118, 0.11);
    r.State(2 * kS, 0.22, 0.11, 0.05, 0, 10, 0);
    r.Pose(2 * kS, 0.51, 0.115, 0.12);
    // Step 11: tracking lost mid-step.
    r.Command(11, rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0);
    r.State(2 * kS, 0.22, 0.11, 0.05, 11, 10, 0);
    r.Pose(2 * kS + kS / 2, 0.51, 0.115, 0.12, false);
    r.State(3 * kS, 0.23, 0.11, 0.05, 0, 11, 0);
    r.Pose(3 * kS, 0.52, 0.115, 0.12);
    // Step 12: refused.
    r.Command(12, rockex_COMMAND_RELATIVE, 0.5, 0.0, 0.0);
    r.State(3 * kS, 0.23, 0.11, 0.05, 0, 11, 12);
    // An ABSOLUTE move: never a row.
    r.Command(13, rockex_COMMAND_ABSOLUTE, 0.3, 0.1, 0.0);
    r.State(3 * kS, 0.23, 0.11, 0.05, 13, 11, 12);
    r.State(3 * kS + kS / 4, 0.30, 0.10, 0.00, 0, 13, 12);
    r.Pose(3 * kS + kS / 4, 0.52, 0.115, 0.12);
    // Step 14: no pose near its end (4.25 s).
    r.Command(14, rockex_COMMAND_RELATIVE, 0.01, -0.005, -0.02);
    r.State(3 * kS + kS / 4, 0.30, 0.10, 0.00, 14, 13, 12);
    r.State(4 * kS + kS / 4, 0.31, 0.095, -0.02, 0, 14, 12);
    // Step 15: new episode, completes; rock length from the new BEGIN.
    r.Begin(6, "train_large", 0.18);
    r.State(4 * kS + kS / 2, 0.31, 0.095, -0.02, 0, 14, 12);  // heartbeat at rest: the step's start
    r.Pose(4 * kS + kS / 2 - 20'000'000, 0.70, 0.10, -0.3);  // 20 ms off: not the step's start (5 ms rule)
    r.Pose(4 * kS + kS / 2 + 4'000'000, 0.60, 0.10, -0.3);  // 4 ms off: within the 5 ms of rig/step_sampler.h
    r.Command(15, rockex_COMMAND_RELATIVE, 0.0, -0.01, 0.0);
    r.State(4 * kS + kS / 2, 0.31, 0.095, -0.02, 15, 14, 12);
    r.State(5 * kS + kS / 4, 0.31, 0.085, -0.02, 0, 15, 12);
    r.Pose(5 * kS + kS / 4, 0.60, 0.09, -0.31);
    // A reset keeps the rig clock: the next episode's first frame has step 15's end stamp.
    r.Begin(7, "train_small", 0.10);
    r.Pose(5 * kS + kS / 4, 0.99, 0.99, 0.99);
    // Step 16: the recording ends mid-step.
    r.Command(16, rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0);
    r.State(5 * kS + kS / 4, 0.31, 0.085, -0.02, 16, 15, 12);
    r.Close();
  }
  const ExtractResult x = ExtractDataset({path.string()});
  fs::remove(path);
  const ExtractCounts& c = x.counts;
  EXPECT_EQ(c.files, 1u);
  EXPECT_EQ(c.undecodable, 0u);
  EXPECT_EQ(c.relative_commands, 6u);  // 10, 11, 12, 14, 15, 16
  EXPECT_EQ(c.completed, 4u);          // 10, 11, 14, 15
  EXPECT_EQ(c.refused, 1u);
  EXPECT_EQ(c.incomplete, 1u);
  EXPECT_EQ(c.lost_tracking, 1u);
  EXPECT_EQ(c.no_pose, 1u);
  ASSERT_EQ(c.rows, 2u);
  const auto& in = x.dataset.inputs;
  const auto& out = x.dataset.outputs;
  const double tol = 1e-12;
  // Row 0 (step 10): xi at t0 = 1 s.
  EXPECT_NEAR(in(0, 0), 0.30, tol);
  EXPECT_NEAR(in(0, 1), 0.02, tol);
  EXPECT_NEAR(in(0, 2), 0.10, tol);
  EXPECT_NEAR(in(0, 3), 0.00, tol);
  EXPECT_NEAR(in(0, 4), 0.10, tol);
  EXPECT_NEAR(in(0, 5), std::atan2(0.01, 0.02), tol);
  EXPECT_NEAR(in(0, 6), std::hypot(0.02, 0.01), tol);
  EXPECT_NEAR(in(0, 7), 0.05, tol);
  // y: x_rb 0.30 -> 0.51 - 0.22 = 0.29; z_rb 0.02 -> 0.115 - 0.11 = 0.005; theta_r 0.10 -> 0.12.
  EXPECT_NEAR(out(0, 0), -0.01, tol);
  EXPECT_NEAR(out(0, 1), -0.015, tol);
  EXPECT_NEAR(out(0, 2), 0.02, tol);
  EXPECT_EQ(x.dataset.episode[0], 5);
  EXPECT_EQ(x.dataset.rock_id[0], "train_small");
  EXPECT_EQ(x.step_start_ns[0], 1 * kS);
  EXPECT_EQ(x.step_end_ns[0], 2 * kS);
  // Row 1 (step 15): the nearest pose 10 ms after t0; dz = -0.01 gives phi = -pi/2.
  EXPECT_NEAR(in(1, 0), 0.60 - 0.31, tol);
  EXPECT_NEAR(in(1, 1), 0.10 - 0.095, tol);
  EXPECT_NEAR(in(1, 3), -0.02, tol);
  EXPECT_NEAR(in(1, 4), 0.18, tol);
  EXPECT_NEAR(in(1, 5), -M_PI / 2, tol);
  EXPECT_NEAR(in(1, 6), 0.01, tol);
  EXPECT_NEAR(out(1, 0), 0.0, tol);
  EXPECT_NEAR(out(1, 1), (0.09 - 0.085) - (0.10 - 0.095), tol);
  EXPECT_NEAR(out(1, 2), -0.01, tol);
  EXPECT_EQ(x.dataset.episode[1], 6);
  EXPECT_EQ(x.dataset.rock_id[1], "train_large");
}

TEST(DatasetExtract, AngleChangeIsWrapped) {
  DatasetExtractor x;
  auto add = [&](const char* topic, const auto& sample) { x.Add(topic, EncodeCdr(sample)); };
  rockex_EpisodeEvent b{};
  b.kind = rockex_EPISODE_BEGIN;
  b.rock_length_m = 0.1;
  add("EpisodeEvent", b);
  rockex_BucketState s{};
  add("BucketState", s);
  rockex_BucketCommand c{};
  c.command_id = 1;
  c.kind = rockex_COMMAND_RELATIVE;
  add("BucketCommand", c);
  s.active_command_id = 1;
  add("BucketState", s);
  rockex_RockPose p{};
  p.tracking_valid = true;
  p.theta_rad = 3.1;
  add("RockPose", p);
  s.stamp_ns = kS;
  s.active_command_id = 0;
  s.last_completed_command_id = 1;
  add("BucketState", s);
  p.stamp_ns = kS;
  p.theta_rad = -3.1;
  add("RockPose", p);
  const ExtractResult r = x.Finish();
  ASSERT_EQ(r.counts.rows, 1u);
  EXPECT_NEAR(r.dataset.outputs(0, 2), 2 * M_PI - 6.2, 1e-12);
  EXPECT_EQ(r.dataset.inputs(0, 6), 0.0);  // no translation: dL_b = 0, phi = 0
  EXPECT_EQ(r.dataset.inputs(0, 5), 0.0);
}

// A campaign's recording: the controller's ControllerState names each
// command's stage. Three completed steps, decided in APPROACH, ENGAGE and
// SCOOP, and one no ControllerState names: --stage engage keeps exactly the
// ENGAGE one, the rest are counted; without a filter every row carries its stage.
TEST(DatasetExtract, StageFilterKeepsExactlyTheStepsDecidedInThatStage) {
  auto feed = [](DatasetExtractor& x) {
    auto add = [&](const char* topic, const auto& sample) { x.Add(topic, EncodeCdr(sample)); };
    rockex_EpisodeEvent b{};
    b.kind = rockex_EPISODE_BEGIN;
    b.episode = 3;
    b.rock_length_m = 0.12;
    add("EpisodeEvent", b);
    rockex_BucketState s{};
    rockex_RockPose p{};
    p.tracking_valid = true;
    p.x_m = 0.5;
    add("BucketState", s);
    add("RockPose", p);
    const rockex_ControllerStage stages[] = {rockex_STAGE_APPROACH, rockex_STAGE_ENGAGE, rockex_STAGE_SCOOP};
    for (uint64_t id = 1; id <= 4; ++id) {
      if (id <= 3) {
        rockex_ControllerState cs{};
        cs.episode = 3;
        cs.command_id = id;
        cs.stage = stages[id - 1];
        add("ControllerState", cs);
      }
      rockex_BucketCommand c{};
      c.command_id = id;
      c.kind = rockex_COMMAND_RELATIVE;
      c.dx_m = 0.01 * static_cast<double>(id);
      add("BucketCommand", c);
      s.active_command_id = id;
      add("BucketState", s);
      s.stamp_ns += kS;
      s.x_m += c.dx_m;
      s.active_command_id = 0;
      s.last_completed_command_id = id;
      add("BucketState", s);
      p.stamp_ns = s.stamp_ns;
      p.x_m += 0.001;
      add("RockPose", p);
    }
  };
  DatasetExtractor all;
  feed(all);
  const ExtractResult everything = all.Finish();
  ASSERT_EQ(everything.counts.rows, 4u);
  EXPECT_EQ(everything.stage, (std::vector<std::string>{"approach", "engage", "scoop", ""}));
  EXPECT_EQ(everything.counts.other_stage, 0u);

  ExtractOptions only_engage;
  only_engage.stage = "engage";
  DatasetExtractor engage(only_engage);
  feed(engage);
  const ExtractResult r = engage.Finish();
  ASSERT_EQ(r.counts.rows, 1u);
  EXPECT_EQ(r.counts.other_stage, 3u);
  EXPECT_EQ(r.stage, (std::vector<std::string>{"engage"}));
  EXPECT_NEAR(r.dataset.inputs(0, 6), 0.02, 1e-12);  // dL_b of command 2, the ENGAGE one
  for (int j = 0; j < 8; ++j) EXPECT_EQ(r.dataset.inputs(0, j), everything.dataset.inputs(1, j)) << j;

  ExtractOptions unknown;
  unknown.stage = "dig";
  EXPECT_THROW(DatasetExtractor{unknown}, std::invalid_argument);
}

TEST(DatasetExtract, UndecodableBytesAreCountedNotFatal) {
  DatasetExtractor x;
  const std::vector<uint8_t> junk{0, 1, 0, 0, 1, 2};
  x.Add("BucketState", junk);
  x.Add("RockPose", std::vector<uint8_t>{9, 9});
  x.Add("Unrelated", junk);
  const ExtractResult r = x.Finish();
  EXPECT_EQ(r.counts.undecodable, 2u);
  EXPECT_EQ(r.counts.rows, 0u);
  EXPECT_THROW(DatasetExtractor(ExtractOptions{0.0, "", ""}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::cli

namespace rockex::cli {
namespace {

// The boundary pose follows the estimator's rule (rig/step_sampler.h): a
// frame 20 ms from the step's end is not its end pose (no row; the
// extractor took frames up to 50 ms off before, the estimator 5 ms), one
// 4 ms off is; an untracked frame nearer than a tracked one is passed over.
TEST(DatasetExtract, StepBoundaryPosesFollowTheEstimatorsRule) {
  for (const int64_t end_offset_ns : {int64_t{20'000'000}, int64_t{4'000'000}}) {
    const fs::path path =
        fs::temp_directory_path() / ("dataset_extract_rule_" + std::to_string(::getpid()) + ".mcap");
    {
      SyntheticRecording r(path.string());
      r.Begin(1, "train_small", 0.10);
      r.State(1 * kS, 0.20, 0.10, 0.00, 0, 0, 0);
      r.Pose(1 * kS - 1'000'000, 0.90, 0.90, 0.9, false);  // nearer, untracked
      r.Pose(1 * kS + 3'000'000, 0.50, 0.12, 0.10);
      r.Command(10, rockex_COMMAND_RELATIVE, 0.02, 0.0, 0.0);
      r.State(1 * kS, 0.20, 0.10, 0.00, 10, 0, 0);
      r.State(2 * kS, 0.22, 0.10, 0.00, 0, 10, 0);
      r.Pose(2 * kS + end_offset_ns, 0.51, 0.12, 0.10);
      r.Close();
    }
    const ExtractResult x = ExtractDataset({path.string()});
    fs::remove(path);
    if (end_offset_ns > 5'000'000) {
      EXPECT_EQ(x.counts.no_pose, 1u);
      EXPECT_EQ(x.counts.rows, 0u);
    } else {
      ASSERT_EQ(x.counts.rows, 1u);
      EXPECT_NEAR(x.dataset.inputs(0, 0), 0.30, 1e-12) << "the tracked frame 3 ms off is the step's start";
      EXPECT_NEAR(x.dataset.outputs(0, 0), (0.51 - 0.22) - 0.30, 1e-12);
    }
  }
}

// Episodes by the rules of rig/episode_tracker.h: a repeated BEGIN (a
// second publisher, transient-local history) does not split an episode, and
// a frame of the old scene recorded after the new BEGIN (stamped before it)
// is not the new episode's. Before, each BEGIN sample started a segment (the
// step after the repeat found no start pose) and a frame went by when it was
// recorded (the old scene's last frame, 1 ms before the reset, was nearer
// the new episode's first step than the new scene's frame 3 ms after).
TEST(DatasetExtract, EpisodesFollowTheEpisodeTracker) {
  const fs::path path = fs::temp_directory_path() / ("dataset_extract_episodes_" + std::to_string(::getpid()) + ".mcap");
  const int64_t reset_ns = 10 * kS;
  {
    SyntheticRecording r(path.string());
    r.Begin(1, "train_small", 0.10, 1 * kS);
    r.State(1 * kS, 0.20, 0.10, 0.00, 0, 0, 0);
    r.Begin(2, "train_large", 0.20, reset_ns);
    r.Pose(reset_ns - 1'000'000, 0.90, 0.10, 0.0);  // the old scene's last frame, recorded late
    r.Pose(reset_ns + 3'000'000, 0.50, 0.12, 0.10);
    r.State(reset_ns, 0.20, 0.10, 0.00, 0, 0, 0);
    r.Begin(2, "train_large", 0.20, reset_ns);  // a repeat
    r.Command(10, rockex_COMMAND_RELATIVE, 0.02, 0.0, 0.0);
    r.State(reset_ns, 0.20, 0.10, 0.00, 10, 0, 0);
    r.State(reset_ns + kS, 0.22, 0.10, 0.00, 0, 10, 0);
    r.Pose(reset_ns + kS, 0.51, 0.12, 0.10);
    r.Close();
  }
  const ExtractResult x = ExtractDataset({path.string()});
  fs::remove(path);
  ASSERT_EQ(x.counts.rows, 1u);
  EXPECT_EQ(x.dataset.episode[0], 2);
  EXPECT_NEAR(x.dataset.inputs(0, 0), 0.30, 1e-12) << "x_rb from the new scene's frame";
  EXPECT_NEAR(x.dataset.inputs(0, 4), 0.20, 1e-12);
}

}  // namespace
}  // namespace rockex::cli
