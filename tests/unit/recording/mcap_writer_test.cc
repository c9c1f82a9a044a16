// McapWriter + McapReader round trip: many messages on several channels,
// chunking, the summary, reading in log-time order, seeking by time.
#include "recording/mcap_writer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>

#include "recording/mcap_reader.h"
#include "recording/mcap_validate.h"
#include "unit/recording/test_files.h"

namespace rockex::recording {
namespace {

using testing::Payload;
using testing::ScratchDir;

struct Written {
  std::vector<Message> messages;  // in write order
  std::map<std::string, uint16_t> channel_ids;
};

// 3 channels, messages interleaved with jittered (not monotone) log times.
Written WriteFile(const std::string& path, int n, McapWriterOptions options) {
  Written w;
  McapWriter writer(path, options);
  uint16_t s1 = writer.AddSchema({0, "rockex::RockPose", "omgidl", "module rockex { struct RockPose { int32 a; }; };"});
  uint16_t s2 = writer.AddSchema({0, "rockex::BucketState", "omgidl", "module rockex { struct BucketState { int32 b; }; };"});
  EXPECT_EQ(writer.AddSchema({0, "rockex::RockPose", "omgidl", "module rockex { struct RockPose { int32 a; }; };"}), s1);
  w.channel_ids["RockPose"] = writer.AddChannel({0, s1, "RockPose", "cdr", {{"partition", "rig/rig1"}}});
  w.channel_ids["BucketState"] = writer.AddChannel({0, s2, "BucketState", "cdr", {{"partition", "rig/rig1"}}});
  for (int k = 0; k < n; ++k) {
    if (k == n / 2) w.channel_ids["Late"] = writer.AddChannel({0, s1, "Late", "cdr", {}});
    uint16_t ch = (k % 3 == 0) ? w.channel_ids["RockPose"] : (k % 3 == 1) ? w.channel_ids["BucketState"]
                                                                           : w.channel_ids.count("Late") ? w.channel_ids["Late"]
                                                                                                         : w.channel_ids["RockPose"];
    uint64_t t = 1'000'000'000ull + static_cast<uint64_t>(k) * 1'000'000ull + (k % 2 == 0 ? 500'000u : 0u);
    Message m{ch, static_cast<uint32_t>(k), t, t - 100, Payload(static_cast<uint64_t>(k), 20 + k % 60)};
    writer.Write(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    w.messages.push_back(std::move(m));
  }
  writer.Close();
  return w;
}

std::vector<Message> SortedByTime(std::vector<Message> v) {
  std::stable_sort(v.begin(), v.end(), [](const Message& a, const Message& b) { return a.log_time_ns < b.log_time_ns; });
  return v;
}

TEST(McapWriter, RoundTripManyMessagesSeveralChannels) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 4096;  // many chunks
  Written w = WriteFile(dir.File("a.mcap"), 5000, o);
  McapReader reader(dir.File("a.mcap"));
  ASSERT_TRUE(reader.indexed());
  EXPECT_EQ(reader.channels().size(), 3u);
  EXPECT_EQ(reader.schemas().size(), 2u);
  EXPECT_EQ(reader.channels().at(w.channel_ids["RockPose"]).metadata.at("partition"), "rig/rig1");
  EXPECT_EQ(reader.SchemaOf(*reader.FindChannel("BucketState"))->name, "rockex::BucketState");
  EXPECT_GT(reader.chunk_indexes().size(), 50u);
  EXPECT_EQ(reader.ReadMessages(), SortedByTime(w.messages));
  EXPECT_EQ(reader.header().library, "rockex 0.1.0");
}

TEST(McapWriter, StatisticsCountEveryChannel) {
  ScratchDir dir;
  Written w = WriteFile(dir.File("a.mcap"), 300, {});
  McapReader reader(dir.File("a.mcap"));
  const Statistics& s = reader.statistics();
  EXPECT_EQ(s.message_count, 300u);
  EXPECT_EQ(s.schema_count, 2u);
  EXPECT_EQ(s.channel_count, 3u);
  EXPECT_EQ(s.chunk_count, reader.chunk_indexes().size());
  uint64_t total = 0;
  for (const auto& [id, n] : s.channel_message_counts) total += n;
  EXPECT_EQ(total, 300u);
  // k%3==0 -> RockPose (100), k%3==1 -> BucketState (100), k%3==2 -> RockPose before k=150, Late after.
  EXPECT_EQ(s.channel_message_counts.at(w.channel_ids["BucketState"]), 100u);
  EXPECT_EQ(s.channel_message_counts.at(w.channel_ids["Late"]), 50u);
  EXPECT_EQ(s.channel_message_counts.at(w.channel_ids["RockPose"]), 150u);
  EXPECT_EQ(s.message_start_time_ns, 1'000'500'000u);
  EXPECT_EQ(s.message_end_time_ns, 1'000'000'000u + 299'000'000u);
}

TEST(McapWriter, OutputValidates) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 1000;
  o.write_through = false;
  o.buffer_bytes = 700;  // chunk headers get patched both in the file and in the buffer
  WriteFile(dir.File("a.mcap"), 2000, o);
  ValidationReport r = Validate(dir.File("a.mcap"));
  EXPECT_TRUE(r.ok()) << (r.errors.empty() ? "" : r.errors.front());
  EXPECT_TRUE(r.has_summary);
  EXPECT_EQ(r.message_count, 2000u);
  EXPECT_GT(r.chunk_count, 100u);
}

TEST(McapWriter, SeekByTimeReturnsExactlyTheWindow) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_duration_ns = 50'000'000;  // ~50 messages per chunk by time
  Written w = WriteFile(dir.File("a.mcap"), 2000, o);
  McapReader reader(dir.File("a.mcap"));
  ASSERT_TRUE(reader.indexed());
  ASSERT_GT(reader.chunk_indexes().size(), 30u);
  ReadOptions window;
  window.start_time_ns = 1'000'000'000ull + 700'000'000ull;   // message 700 (even, +0.5 ms) is after this
  window.end_time_ns = 1'000'000'000ull + 899'000'000ull;     // message 899 (odd) is at this time exactly
  std::vector<Message> expect;
  for (const auto& m : SortedByTime(w.messages)) {
    if (m.log_time_ns >= window.start_time_ns && m.log_time_ns <= window.end_time_ns) expect.push_back(m);
  }
  ASSERT_EQ(expect.size(), 200u);
  EXPECT_EQ(reader.ReadMessages(window), expect);

  window.topics = {"BucketState"};
  std::vector<Message> bucket;
  for (const auto& m : expect) {
    if (m.channel_id == w.channel_ids["BucketState"]) bucket.push_back(m);
  }
  EXPECT_EQ(reader.ReadMessages(window), bucket);
  window.topics = {"NoSuchTopic"};
  EXPECT_TRUE(reader.ReadMessages(window).empty());
}

TEST(McapWriter, EmptyFileIsValid) {
  ScratchDir dir;
  { McapWriter writer(dir.File("e.mcap")); }
  EXPECT_TRUE(Validate(dir.File("e.mcap")).ok());
  McapReader reader(dir.File("e.mcap"));
  EXPECT_TRUE(reader.ReadMessages().empty());
  EXPECT_EQ(reader.statistics().message_count, 0u);
}

TEST(McapWriter, RejectsBadInput) {
  ScratchDir dir;
  McapWriterOptions zero;
  zero.chunk_size_bytes = 0;
  EXPECT_THROW(McapWriter(dir.File("z.mcap"), zero), std::invalid_argument);
  EXPECT_THROW(McapWriter("/nonexistent_dir/x.mcap"), McapError);
  McapWriter writer(dir.File("b.mcap"));
  uint8_t byte = 0;
  EXPECT_THROW(writer.Write(1, 0, 0, 0, {&byte, 1}), std::invalid_argument);
  EXPECT_THROW(writer.AddChannel({0, 9, "t", "cdr", {}}), std::invalid_argument);
  EXPECT_THROW(writer.AddChannel({0, 0, "", "cdr", {}}), std::invalid_argument);
  uint16_t s = writer.AddSchema({5, "a", "omgidl", "x"});
  EXPECT_EQ(s, 5);
  EXPECT_THROW(writer.AddSchema({5, "b", "omgidl", "y"}), std::invalid_argument);
  writer.Close();
  EXPECT_THROW(writer.AddSchema({0, "c", "omgidl", "z"}), McapError);
}

TEST(McapWriter, LinearReadOfFileWithoutSummaryMatchesIndexedRead) {
  ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 2000;
  Written w = WriteFile(dir.File("a.mcap"), 500, o);
  // Cut the summary off: keep everything up to (not including) Data End.
  auto bytes = testing::ReadBytes(dir.File("a.mcap"));
  McapReader full(dir.File("a.mcap"));
  const uint64_t data_end_at = full.chunk_indexes().back().chunk_start_offset +
                               full.chunk_indexes().back().chunk_length +
                               full.chunk_indexes().back().message_index_length;
  testing::WriteBytes(dir.File("cut.mcap"), bytes, data_end_at);
  McapReader cut(dir.File("cut.mcap"));
  EXPECT_FALSE(cut.indexed());
  EXPECT_EQ(cut.ReadMessages(), SortedByTime(w.messages));
  EXPECT_EQ(cut.statistics().message_count, 500u);
}

}  // namespace
}  // namespace rockex::recording
