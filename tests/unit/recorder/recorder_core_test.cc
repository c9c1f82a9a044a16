// RecorderCore: channel/schema layout, per-channel sequences, rotation per
// episode (and not on a repeated BEGIN), size rotation into parts, no
// rotation in mode none, flush at END, naming.
#include "services/recorder/recorder_core.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "recording/mcap_reader.h"
#include "recording/mcap_validate.h"

namespace rockex::recorder {
namespace {

namespace fs = std::filesystem;
enum class Kind { kBegin, kEnd };

class RecorderCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("recorder_core_test_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  RecorderConfig Config(RotateMode mode) {
    RecorderConfig c;
    c.out_dir = dir_.string();
    c.rig = "rigA";
    c.mode = mode;
    // 2021-01-02 03:04:05 UTC
    c.clock = [] { return std::chrono::system_clock::time_point(std::chrono::seconds(1609556645)); };
    return c;
  }
  static std::vector<TopicSpec> Topics() {
    return {TopicSpec{"RockPose", "rockex::RockPose", "module rockex { struct RockPose { long a; }; };", "rig/rigA"},
            TopicSpec{"EpisodeEvent", "rockex::EpisodeEvent", "module rockex { struct EpisodeEvent { long b; }; };",
                      "rig/rigA"}};
  }
  static RecordedSample Pose(int64_t t, uint8_t byte) {
    RecordedSample s;
    s.topic_index = 0;
    s.cdr = {0, 1, 0, 0, byte, byte, byte, byte};
    s.source_timestamp_ns = t - 5;
    s.receive_time_ns = t;
    return s;
  }
  static RecordedSample Event(int64_t t, Kind k, uint32_t episode) {
    RecordedSample s;
    s.topic_index = 1;
    s.cdr = {0, 1, 0, 0, static_cast<uint8_t>(episode), 0, 0, 0};
    s.source_timestamp_ns = t;
    s.receive_time_ns = t;
    rig::EpisodeEvent e;
    e.episode = episode;
    e.kind = k == Kind::kBegin ? rig::EpisodeEventKind::kBegin : rig::EpisodeEventKind::kEnd;
    e.stamp_ns = t;
    s.episode = e;
    return s;
  }
  fs::path dir_;
};

TEST(RotationDecisionTest, Table) {
  rig::EpisodeEvent b3, e3;
  b3.episode = e3.episode = 3;
  e3.kind = rig::EpisodeEventKind::kEnd;
  using C = rig::EpisodeChange;
  const auto P = RotateMode::kPerEpisode;
  // per-episode: a BEGIN that began an episode rotates (also a number reused after its END).
  EXPECT_TRUE(RotationDecision(P, b3, C::kBegun, 2u, false).rotate_before);
  EXPECT_TRUE(RotationDecision(P, b3, C::kBegun, 3u, true).rotate_before);
  // ... not into the file opened for it before its BEGIN came, nor with no file open.
  EXPECT_FALSE(RotationDecision(P, b3, C::kBegun, 3u, false).rotate_before);
  EXPECT_FALSE(RotationDecision(P, b3, C::kBegun, std::nullopt, false).rotate_before);
  // A repeat (second publisher, history) or a BEGIN whose END came first does not rotate.
  EXPECT_FALSE(RotationDecision(P, b3, C::kRepeat, 3u, false).rotate_before);
  EXPECT_FALSE(RotationDecision(P, b3, C::kRepeat, 3u, true).rotate_before);
  EXPECT_FALSE(RotationDecision(P, b3, C::kLateBegin, 2u, false).rotate_before);
  EXPECT_FALSE(RotationDecision(RotateMode::kSize, b3, C::kBegun, 2u, false).rotate_before);
  EXPECT_FALSE(RotationDecision(RotateMode::kNone, b3, C::kBegun, 2u, false).rotate_before);
  // END flushes in every mode and never rotates.
  for (auto m : {RotateMode::kPerEpisode, RotateMode::kSize, RotateMode::kNone}) {
    for (auto c : {C::kEnded, C::kRepeat, C::kEndBeforeBegin}) {
      EXPECT_TRUE(RotationDecision(m, e3, c, 3u, false).flush_after);
      EXPECT_FALSE(RotationDecision(m, e3, c, 3u, false).rotate_before);
    }
  }
  EXPECT_EQ(ParseRotateMode("size"), RotateMode::kSize);
  EXPECT_THROW(ParseRotateMode("daily"), std::invalid_argument);
}

// A drain round in take order: poses of episode 1 (stamped after its BEGIN)
// taken before the BEGIN, and a pose of the old episode. In source time order
// the old pose stays in the episode-0 file and every episode-1 pose follows
// its BEGIN into the episode-1 file.
TEST_F(RecorderCoreTest, ARoundInSourceTimeOrderPutsAnEpisodesFirstPosesInItsFile) {
  std::vector<RecordedSample> round;
  round.push_back(Pose(1010, 2));  // source 1005, after the BEGIN
  round.push_back(Pose(1020, 3));  // source 1015
  round.push_back(Pose(1000, 1));  // source 995, before the BEGIN: episode 0
  round.push_back(Event(1001, Kind::kBegin, 1));
  RecordedSample same = Pose(1020, 4);  // the same stamp as the pose before it: take order kept
  round.push_back(same);
  OrderRound(round);
  ASSERT_EQ(round.size(), 5u);
  EXPECT_EQ(round[0].cdr[4], 1);
  EXPECT_TRUE(round[1].episode.has_value());
  EXPECT_EQ(round[2].cdr[4], 2);
  EXPECT_EQ(round[3].cdr[4], 3);
  EXPECT_EQ(round[4].cdr[4], 4);
  std::vector<std::string> files;
  {
    RecorderCore core(Config(RotateMode::kPerEpisode), Topics());
    for (const auto& r : round) core.Record(r);
    core.Close();
    files = core.files();
  }
  ASSERT_EQ(files.size(), 2u);
  recording::McapReader ep0(files[0]), ep1(files[1]);
  EXPECT_EQ(ep0.ReadMessages().size(), 1u);
  const auto msgs = ep1.ReadMessages();
  ASSERT_EQ(msgs.size(), 4u);
  EXPECT_EQ(msgs[0].channel_id, ep1.FindChannel("/rigA/EpisodeEvent")->id);
  for (std::size_t i = 1; i < msgs.size(); ++i) EXPECT_EQ(msgs[i].data[4], i + 1) << i;
}

// The recorder's drain round: the EpisodeEvent reader is taken first and
// again last, so a BEGIN that reaches it while the pose reader is taken (the
// pose written just after the BEGIN, taken first) is in the same round and
// sorted ahead of the pose.
TEST_F(RecorderCoreTest, ADrainRoundTakesTheEpisodeReaderFirstAndLast) {
  std::vector<std::size_t> order;
  bool begin_arrived = false;
  int poses_left = 1;
  auto take = [&](std::size_t i, std::vector<RecordedSample>& out) {
    order.push_back(i);
    if (i == 0 && poses_left > 0) {
      --poses_left;
      out.push_back(Pose(1010, 2));  // source 1005: written after the BEGIN
      begin_arrived = true;          // ... which reaches its reader meanwhile
      return true;
    }
    if (i == 1 && begin_arrived) {
      out.push_back(Event(1001, Kind::kBegin, 1));
      begin_arrived = false;
      return true;
    }
    return false;
  };
  std::vector<RecordedSample> round{Pose(1, 9)};  // a previous round's leftover: cleared
  EXPECT_TRUE(DrainRound(3, 1, take, round));
  EXPECT_EQ(order, (std::vector<std::size_t>{1, 0, 2, 1}));
  ASSERT_EQ(round.size(), 2u);
  EXPECT_TRUE(round[0].episode.has_value());
  EXPECT_EQ(round[1].cdr[4], 2);
  order.clear();
  EXPECT_FALSE(DrainRound(3, 1, take, round));  // nothing left
  EXPECT_TRUE(round.empty());
  order.clear();
  poses_left = 1;
  EXPECT_TRUE(DrainRound(2, std::nullopt, take, round));  // no EpisodeEvent reader: each once
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1}));
}

TEST_F(RecorderCoreTest, PerEpisodeFilesWithBeginFirstAndContinuousSequences) {
  std::vector<std::string> files;
  {
    RecorderCore core(Config(RotateMode::kPerEpisode), Topics());
    core.Record(Pose(1000, 1));                       // before any BEGIN: episode 0 file
    core.Record(Event(2000, Kind::kBegin, 1));
    core.Record(Pose(3000, 2));
    core.Record(Event(3500, Kind::kBegin, 1));        // repeated BEGIN (second publisher): same file
    core.Record(Event(4000, Kind::kEnd, 1));
    core.Record(Event(5000, Kind::kBegin, 2));
    core.Record(Pose(6000, 3));
    core.Close();
    files = core.files();
    EXPECT_EQ(core.stats().messages, 7u);
    EXPECT_EQ(core.stats().per_topic, (std::vector<uint64_t>{3, 4}));
    EXPECT_EQ(core.stats().episodes_begun, 2u);
    EXPECT_EQ(core.stats().episode_events.repeats, 1u);
    EXPECT_EQ(core.stats().episodes_ended, 1u);
  }
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(files[0], (dir_ / "rigA_20210102-030405_ep0000.mcap").string());
  EXPECT_EQ(files[1], (dir_ / "rigA_20210102-030405_ep0001.mcap").string());
  EXPECT_EQ(files[2], (dir_ / "rigA_20210102-030405_ep0002.mcap").string());
  for (const auto& f : files) EXPECT_TRUE(recording::Validate(f).ok()) << f;

  recording::McapReader ep1(files[1]);
  const auto msgs = ep1.ReadMessages();
  ASSERT_EQ(msgs.size(), 4u);
  const recording::Channel* events = ep1.FindChannel("/rigA/EpisodeEvent");
  const recording::Channel* poses = ep1.FindChannel("/rigA/RockPose");
  ASSERT_NE(events, nullptr);
  ASSERT_NE(poses, nullptr);
  EXPECT_EQ(msgs[0].channel_id, events->id);  // BEGIN opens its file
  EXPECT_EQ(msgs[0].log_time_ns, 2000u);
  EXPECT_EQ(msgs[1].channel_id, poses->id);
  EXPECT_EQ(msgs[1].sequence, 2u);            // per channel, continuing from file 0
  EXPECT_EQ(msgs[1].publish_time_ns, 2995u);
  EXPECT_EQ(msgs[1].data, (std::vector<uint8_t>{0, 1, 0, 0, 2, 2, 2, 2}));
  EXPECT_EQ(msgs[3].sequence, 3u);            // events: BEGIN 1 (1), BEGIN 1 again (2), END (3)
  EXPECT_EQ(poses->message_encoding, "cdr");
  EXPECT_EQ(poses->metadata.at("partition"), "rig/rigA");
  EXPECT_EQ(poses->metadata.at("type"), "rockex::RockPose");
  EXPECT_EQ(poses->metadata.at("dds_topic"), "RockPose");
  const recording::Schema* schema = ep1.SchemaOf(*poses);
  ASSERT_NE(schema, nullptr);
  EXPECT_EQ(schema->encoding, "omgidl");
  EXPECT_EQ(schema->name, "rockex::RockPose");
  EXPECT_NE(schema->data.find("struct RockPose"), std::string::npos);
  // Every file carries every channel, so each is readable alone.
  recording::McapReader ep2(files[2]);
  EXPECT_EQ(ep2.channels().size(), 2u);
}

// A campaign's END of 2 overtook rig_sim's BEGIN of 2: the late BEGIN is
// recorded where it lands and opens no file of an episode that is over.
TEST_F(RecorderCoreTest, ALateBeginOpensNoFile) {
  RecorderCore core(Config(RotateMode::kPerEpisode), Topics());
  core.Record(Event(1000, Kind::kBegin, 1));
  core.Record(Event(2000, Kind::kEnd, 2));
  core.Record(Event(2001, Kind::kBegin, 2));
  core.Record(Pose(2500, 1));
  core.Record(Event(3000, Kind::kBegin, 3));
  core.Close();
  ASSERT_EQ(core.files().size(), 2u);
  EXPECT_EQ(core.files()[1], (dir_ / "rigA_20210102-030405_ep0003.mcap").string());
  EXPECT_EQ(recording::McapReader(core.files()[0]).statistics().message_count, 4u);
  EXPECT_EQ(core.stats().episode_events.late_begins, 1u);
}

TEST_F(RecorderCoreTest, SizeLimitSplitsAnEpisodeIntoParts) {
  RecorderConfig c = Config(RotateMode::kPerEpisode);
  c.limits.max_file_bytes = 600;
  std::vector<std::string> files;
  {
    RecorderCore core(c, Topics());
    core.Record(Event(1, Kind::kBegin, 7));
    for (int i = 0; i < 40; ++i) core.Record(Pose(10 + i, static_cast<uint8_t>(i)));
    core.Close();
    files = core.files();
  }
  ASSERT_GE(files.size(), 2u);
  EXPECT_EQ(files[0], (dir_ / "rigA_20210102-030405_ep0007.mcap").string());
  EXPECT_EQ(files[1], (dir_ / "rigA_20210102-030405_ep0007_p01.mcap").string());
  uint64_t total = 0;
  for (const auto& f : files) {
    EXPECT_TRUE(recording::Validate(f).ok()) << f;
    total += recording::McapReader(f).statistics().message_count;
  }
  EXPECT_EQ(total, 41u);
}

TEST_F(RecorderCoreTest, ModeNoneWritesOneFileAndEndFlushes) {
  RecorderConfig c = Config(RotateMode::kNone);
  c.limits.max_file_bytes = 100;  // ignored in mode none
  RecorderCore core(c, Topics());
  core.Record(Event(1, Kind::kBegin, 1));
  core.Record(Pose(2, 1));
  core.Record(Event(3, Kind::kEnd, 1));
  core.Record(Event(4, Kind::kBegin, 2));
  core.Record(Pose(5, 2));
  ASSERT_EQ(core.files().size(), 1u);
  // The END flushed the chunk: a reader of the still-open file sees the
  // first three messages without salvaging.
  recording::McapReader open_file(core.files()[0]);
  EXPECT_GE(open_file.statistics().message_count, 3u);
  core.Close();
  EXPECT_EQ(recording::McapReader(core.files()[0]).statistics().message_count, 5u);
}

TEST_F(RecorderCoreTest, ExistingNameIsNeverOverwritten) {
  { RecorderCore(Config(RotateMode::kPerEpisode), Topics()).Record(Pose(1, 1)); }
  RecorderCore core(Config(RotateMode::kPerEpisode), Topics());
  core.Record(Pose(2, 2));
  core.Close();
  EXPECT_EQ(core.files()[0], (dir_ / "rigA_20210102-030405_ep0000_p01.mcap").string());
  EXPECT_EQ(recording::McapReader((dir_ / "rigA_20210102-030405_ep0000.mcap").string()).statistics().message_count, 1u);
}

TEST_F(RecorderCoreTest, BadInputThrows) {
  EXPECT_THROW(RecorderCore(Config(RotateMode::kNone), {}), std::invalid_argument);
  RecorderConfig bad = Config(RotateMode::kNone);
  bad.rig = "rig/1";
  EXPECT_THROW(RecorderCore(bad, Topics()), std::invalid_argument);
  auto topics = Topics();
  topics[0].idl_text.clear();
  EXPECT_THROW(RecorderCore(Config(RotateMode::kNone), topics), std::invalid_argument);
  RecorderCore core(Config(RotateMode::kNone), Topics());
  RecordedSample s = Pose(1, 1);
  s.topic_index = 9;
  EXPECT_THROW(core.Record(s), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::recorder
