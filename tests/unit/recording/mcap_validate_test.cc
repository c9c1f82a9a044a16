// Validate: a good file passes with the right counts; a flipped byte in a
// chunk, the data section or the summary, or a wrong index, is reported.
#include "recording/mcap_validate.h"

#include <gtest/gtest.h>

#include <cstring>

#include "recording/mcap_reader.h"
#include "recording/mcap_recover.h"
#include "recording/mcap_writer.h"
#include "unit/recording/test_files.h"

namespace rockex::recording {
namespace {

using testing::Payload;
using testing::ScratchDir;

void WriteSample(const std::string& path) {
  McapWriterOptions o;
  o.chunk_size_bytes = 500;
  McapWriter w(path, o);
  uint16_t s = w.AddSchema({0, "x", "omgidl", "struct x { long a; };"});
  uint16_t a = w.AddChannel({0, s, "A", "cdr", {{"k", "v"}}});
  uint16_t b = w.AddChannel({0, s, "B", "cdr", {}});
  for (uint32_t k = 0; k < 100; ++k) w.Write(k % 3 ? a : b, k, 1000 + k, 1000 + k, Payload(k, 40));
  w.Close();
}

bool HasError(const ValidationReport& r, const std::string& needle) {
  for (const auto& e : r.errors) {
    if (e.find(needle) != std::string::npos) return true;
  }
  return false;
}

TEST(Validate, GoodFileReportsCounts) {
  ScratchDir dir;
  WriteSample(dir.File("a.mcap"));
  ValidationReport r = Validate(dir.File("a.mcap"));
  ASSERT_TRUE(r.ok()) << r.errors.front();
  EXPECT_EQ(r.message_count, 100u);
  EXPECT_EQ(r.schema_count, 1u);
  EXPECT_EQ(r.channel_count, 2u);
  EXPECT_EQ(r.channel_message_counts.at(1), 66u);  // k % 3 != 0
  EXPECT_EQ(r.channel_message_counts.at(2), 34u);
  EXPECT_EQ(r.message_start_time_ns, 1000u);
  EXPECT_EQ(r.message_end_time_ns, 1099u);
  EXPECT_GT(r.chunk_count, 5u);
}

TEST(Validate, DetectsChunkCrcMismatch) {
  ScratchDir dir;
  WriteSample(dir.File("a.mcap"));
  auto bytes = testing::ReadBytes(dir.File("a.mcap"));
  uint64_t at = 0;
  {
    McapReader reader(dir.File("a.mcap"));
    reader.ForEachMessage({}, [&](const MessageView& m) {
      if (m.sequence == 50) at = m.file_offset + m.record_size - 1;  // last payload byte of message 50
    });
  }
  ASSERT_GT(at, 0u);
  bytes[at] ^= 0x5A;
  testing::WriteBytes(dir.File("bad.mcap"), bytes, bytes.size());
  ValidationReport r = Validate(dir.File("bad.mcap"));
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE(HasError(r, "Chunk CRC mismatch"));
  EXPECT_TRUE(HasError(r, "Data End CRC mismatch"));
  EXPECT_FALSE(HasError(r, "summary CRC"));
  // Recovery keeps the (corrupt) message but says so.
  RecoveryReport rep = Recover(dir.File("bad.mcap"), dir.File("rec.mcap"));
  EXPECT_EQ(rep.messages, 100u);
  ASSERT_FALSE(rep.warnings.empty());
  EXPECT_NE(rep.warnings.front().find("CRC mismatch"), std::string::npos);
}

TEST(Validate, DetectsSummaryCorruption) {
  ScratchDir dir;
  WriteSample(dir.File("a.mcap"));
  auto bytes = testing::ReadBytes(dir.File("a.mcap"));
  uint64_t summary_start = 0;
  std::memcpy(&summary_start, bytes.data() + bytes.size() - 8 - 20 - 9 + 9, 8);  // footer.summary_start
  ASSERT_GT(summary_start, 0u);
  // The first summary record is a Schema; flip a byte of its name.
  bytes[summary_start + 9 + 2 + 4] ^= 0x01;
  testing::WriteBytes(dir.File("bad.mcap"), bytes, bytes.size());
  ValidationReport r = Validate(dir.File("bad.mcap"));
  EXPECT_TRUE(HasError(r, "summary CRC mismatch"));
  EXPECT_TRUE(HasError(r, "summary Schemas differ"));
}

TEST(Validate, DetectsTruncationAndGarbage) {
  ScratchDir dir;
  WriteSample(dir.File("a.mcap"));
  auto bytes = testing::ReadBytes(dir.File("a.mcap"));
  testing::WriteBytes(dir.File("cut.mcap"), bytes, bytes.size() - 1);
  ValidationReport cut = Validate(dir.File("cut.mcap"));
  EXPECT_TRUE(HasError(cut, "trailing magic"));
  EXPECT_EQ(cut.message_count, 100u);  // the data section is still checked and counted
  EXPECT_FALSE(cut.has_summary);
  testing::WriteBytes(dir.File("junk.mcap"), std::vector<uint8_t>(64, 0), 64);
  EXPECT_TRUE(HasError(Validate(dir.File("junk.mcap")), "leading magic"));
  EXPECT_THROW(Validate(dir.File("missing.mcap")), McapError);
}

}  // namespace
}  // namespace rockex::recording
