// RotatingMcapWriter: size, time and explicit rotation; each file complete
// with every schema and channel; no message lost or duplicated across files.
#include "recording/rotating_writer.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "recording/mcap_reader.h"
#include "recording/mcap_validate.h"
#include "unit/recording/test_files.h"

namespace rockex::recording {
namespace {

using testing::Payload;
using testing::ScratchDir;

TEST(RotatingMcapWriter, SizeLimitSplitsWithoutLoss) {
  ScratchDir dir;
  RotatingMcapWriter w([&](uint32_t i) { return dir.File("part" + std::to_string(i) + ".mcap"); },
                       {10'000, 0});
  uint16_t s = w.AddSchema({0, "x", "omgidl", "struct x { long a; };"});
  uint16_t a = w.AddChannel({0, s, "A", "cdr", {}});
  uint16_t b = w.AddChannel({0, s, "B", "cdr", {}});
  for (uint32_t k = 0; k < 1000; ++k) w.Write(k % 2 ? a : b, k, k, k, Payload(k, 70));
  w.Close();
  const auto& files = w.finished_files();
  // ~100 bytes per message: 1000 messages make ~100 kB, about 10 files of ~10 kB.
  ASSERT_GE(files.size(), 9u);
  ASSERT_LE(files.size(), 11u);
  uint32_t next = 0;
  for (const auto& f : files) {
    ValidationReport v = Validate(f);
    ASSERT_TRUE(v.ok()) << f << ": " << v.errors.front();
    // Past the limit: at most one message, then the closing chunk's message
    // indexes (16 bytes per message: ~1.6 kB here) and the summary.
    EXPECT_LE(v.file_bytes, 10'000u + 3'000u);
    McapReader r(f);
    EXPECT_EQ(r.channels().size(), 2u);
    EXPECT_EQ(r.channels().at(a).topic, "A");
    for (const auto& m : r.ReadMessages()) {
      EXPECT_EQ(m.sequence, next);
      EXPECT_EQ(m.channel_id, next % 2 ? a : b);
      ++next;
    }
  }
  EXPECT_EQ(next, 1000u);
}

TEST(RotatingMcapWriter, TimeLimitAndExplicitRotation) {
  ScratchDir dir;
  RotatingMcapWriter w([&](uint32_t i) { return dir.File("t" + std::to_string(i) + ".mcap"); },
                       {0, 1'000'000'000});
  uint16_t s = w.AddSchema({0, "x", "omgidl", "struct x { long a; };"});
  uint16_t a = w.AddChannel({0, s, "A", "cdr", {}});
  EXPECT_FALSE(w.current_path().has_value());
  for (uint32_t k = 0; k < 35; ++k) w.Write(a, k, k * 100'000'000ull, 0, Payload(k, 10));  // 3.4 s
  EXPECT_EQ(*w.current_path(), dir.File("t3.mcap"));
  w.Rotate();  // episode end
  uint16_t late = w.AddChannel({0, s, "Late", "cdr", {}});
  w.Write(late, 99, 5'000'000'000ull, 0, Payload(99, 10));
  w.Close();
  ASSERT_EQ(w.finished_files().size(), 5u);
  const uint64_t expect_counts[] = {10, 10, 10, 5, 1};
  for (size_t i = 0; i < 5; ++i) {
    McapReader r(w.finished_files()[i]);
    EXPECT_EQ(r.statistics().message_count, expect_counts[i]) << i;
  }
  McapReader last(w.finished_files()[4]);
  EXPECT_EQ(last.channels().size(), 2u);
  EXPECT_THROW(w.Write(77, 0, 0, 0, Payload(0, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::recording
