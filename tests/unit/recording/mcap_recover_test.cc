// Recover: a file cut at every byte offset gives back exactly the messages
// whose records were complete; a writer killed with SIGKILL loses none of
// the messages it reported written.
#include "recording/mcap_recover.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <stdexcept>

#include "recording/mcap_reader.h"
#include "recording/mcap_validate.h"
#include "unit/recording/test_files.h"

namespace rockex::recording {
namespace {

using testing::Payload;
using testing::ScratchDir;

// A small file: 2 schemas, 2 channels, 40 messages in chunks of ~300 bytes;
// the second channel is added mid-chunk.
std::vector<Message> WriteSmall(const std::string& path) {
  McapWriterOptions o;
  o.chunk_size_bytes = 300;
  McapWriter w(path, o);
  uint16_t s1 = w.AddSchema({0, "rockex::RockPose", "omgidl", "module rockex { struct RockPose { long a; }; };"});
  uint16_t c1 = w.AddChannel({0, s1, "RockPose", "cdr", {{"partition", "rig/a"}}});
  std::vector<Message> out;
  uint16_t c2 = 0;
  for (uint32_t k = 0; k < 40; ++k) {
    if (k == 3) {
      uint16_t s2 = w.AddSchema({0, "rockex::BucketState", "omgidl", "module rockex { struct BucketState { long b; }; };"});
      c2 = w.AddChannel({0, s2, "BucketState", "cdr", {}});
    }
    Message m{(k >= 3 && k % 2 == 1) ? c2 : c1, k, 100 + k, 50 + k, Payload(k, 8 + k % 13)};
    w.Write(m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns, m.data);
    out.push_back(m);
  }
  w.Close();
  return out;
}

TEST(Recover, TruncationAtEveryByteKeepsEveryCompleteMessage) {
  ScratchDir dir;
  const std::string full = dir.File("full.mcap");
  const std::vector<Message> written = WriteSmall(full);
  const auto bytes = testing::ReadBytes(full);
  // Where each message record ends, from the complete file.
  std::vector<uint64_t> ends;
  {
    McapReader reader(full);
    reader.ForEachMessage({}, [&](const MessageView& m) { ends.push_back(m.file_offset + m.record_size); });
  }
  ASSERT_EQ(ends.size(), written.size());
  ASSERT_TRUE(std::is_sorted(ends.begin(), ends.end()));  // log time increases with file position here

  const std::string cut = dir.File("cut.mcap");
  const std::string out = dir.File("out.mcap");
  uint64_t checked = 0;
  for (size_t n = 0; n <= bytes.size(); ++n) {
    testing::WriteBytes(cut, bytes, n);
    RecoveryReport rep = Recover(cut, out);
    const size_t expect = static_cast<size_t>(std::count_if(ends.begin(), ends.end(), [&](uint64_t e) { return e <= n; }));
    ASSERT_EQ(rep.messages, expect) << "cut at " << n;
    ValidationReport v = Validate(out);
    ASSERT_TRUE(v.ok()) << "cut at " << n << ": " << v.errors.front();
    ASSERT_EQ(v.message_count, expect);
    McapReader reader(out);
    std::vector<Message> got = reader.ReadMessages();
    ASSERT_EQ(got, std::vector<Message>(written.begin(), written.begin() + static_cast<long>(expect))) << "cut at " << n;
    ++checked;
  }
  EXPECT_EQ(checked, bytes.size() + 1);
  RecoveryReport whole = Recover(full, out);
  EXPECT_TRUE(whole.input_complete);
  EXPECT_EQ(whole.messages, 40u);
  EXPECT_EQ(whole.schemas, 2u);
  EXPECT_EQ(whole.channels, 2u);
  EXPECT_EQ(whole.chunks_salvaged, 0u);
  EXPECT_TRUE(whole.warnings.empty());
}

TEST(Recover, OpenChunkOfAnUnclosedWriterIsSalvaged) {
  ScratchDir dir;
  const std::string path = dir.File("open.mcap");
  McapWriter w(path);  // 1 MiB chunks: everything stays in one open chunk
  uint16_t s = w.AddSchema({0, "x", "omgidl", "struct x { long a; };"});
  uint16_t c = w.AddChannel({0, s, "X", "cdr", {}});
  for (uint32_t k = 0; k < 100; ++k) w.Write(c, k, k, k, Payload(k, 30));
  // Copy the file as a SIGKILL would leave it (the writer is still open).
  const auto bytes = testing::ReadBytes(path);
  testing::WriteBytes(dir.File("killed.mcap"), bytes, bytes.size());
  EXPECT_FALSE(Validate(dir.File("killed.mcap")).ok());
  RecoveryReport rep = Recover(dir.File("killed.mcap"), dir.File("rec.mcap"));
  EXPECT_EQ(rep.messages, 100u);
  EXPECT_EQ(rep.chunks_salvaged, 1u);
  EXPECT_FALSE(rep.input_complete);
  EXPECT_EQ(rep.used_bytes, bytes.size());
  EXPECT_TRUE(Validate(dir.File("rec.mcap")).ok());
  // The reader also reads the unrecovered file linearly.
  McapReader killed(dir.File("killed.mcap"));
  EXPECT_FALSE(killed.indexed());
  EXPECT_EQ(killed.ReadMessages().size(), 100u);  // salvaged from the open chunk, like Recover
  w.Close();
}

TEST(Recover, RejectsNonMcapAndSameFile) {
  ScratchDir dir;
  testing::WriteBytes(dir.File("junk"), std::vector<uint8_t>(100, 'x'), 100);
  EXPECT_THROW(Recover(dir.File("junk"), dir.File("o.mcap")), McapError);
  WriteSmall(dir.File("a.mcap"));
  EXPECT_THROW(Recover(dir.File("a.mcap"), dir.File("a.mcap")), std::invalid_argument);
}

// The child writes messages forever and, after each Write() returns, sends
// the count written so far; the parent kills it and recovers.
TEST(Recover, SigkilledWriterLosesNoReportedMessage) {
  ScratchDir dir;
  const std::string path = dir.File("kill.mcap");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    McapWriterOptions o;
    o.chunk_size_bytes = 64 << 10;  // several chunks close while it runs
    McapWriter w(path, o);
    uint16_t s = w.AddSchema({0, "x", "omgidl", "struct x { long a; };"});
    uint16_t c1 = w.AddChannel({0, s, "A", "cdr", {}});
    uint16_t c2 = w.AddChannel({0, s, "B", "cdr", {}});
    for (uint64_t k = 1;; ++k) {
      w.Write(k % 2 ? c1 : c2, static_cast<uint32_t>(k), k * 1000, k * 1000, Payload(k, 72));
      if (::write(fds[1], &k, sizeof k) != static_cast<ssize_t>(sizeof k)) ::_exit(2);
    }
  }
  ::close(fds[1]);
  uint64_t reported = 0;
  uint64_t k = 0;
  while (reported < 30000 && ::read(fds[0], &k, sizeof k) == static_cast<ssize_t>(sizeof k)) reported = k;
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  // Drain what it reported before dying.
  while (::read(fds[0], &k, sizeof k) == static_cast<ssize_t>(sizeof k)) reported = k;
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  ::close(fds[0]);
  ASSERT_GE(reported, 30000u);

  RecoveryReport rep = Recover(path, dir.File("rec.mcap"));
  EXPECT_GE(rep.messages, reported);
  EXPECT_LE(rep.messages, reported + 1);  // at most the one written but not yet reported
  EXPECT_GE(rep.chunks_complete, 1u);
  McapReader reader(dir.File("rec.mcap"));
  ASSERT_TRUE(reader.indexed());
  uint64_t expect_seq = 1;
  bool in_order = true;
  reader.ForEachMessage({}, [&](const MessageView& m) {
    in_order = in_order && m.sequence == expect_seq && m.log_time_ns == expect_seq * 1000 &&
               std::vector<uint8_t>(m.data.begin(), m.data.end()) == Payload(expect_seq, 72);
    ++expect_seq;
  });
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expect_seq - 1, rep.messages);
}

}  // namespace
}  // namespace rockex::recording
