// The parser on damaged versions of valid datagrams of every version: every
// truncation is an error (with or without a header that agrees), every
// single-byte corruption is an error or decodes to bytes the encoder gives
// back, and nothing reads out of bounds (run under ASan in the fuzz target).
#include <gtest/gtest.h>

#include "natnet/frame_encoder.h"
#include "natnet/frame_parser.h"
#include "natnet_seeds.h"

namespace rockex::natnet {
namespace {

TEST(FrameRobustness, EveryTruncationIsAnError) {
  for (const auto& [version, datagram] : testing::SeedDatagrams()) {
    for (std::size_t n = 0; n < datagram.size(); ++n) {
      std::vector<uint8_t> cut(datagram.begin(), datagram.begin() + static_cast<std::ptrdiff_t>(n));
      const ParseResult as_sent = ParseFrameOfData(cut, version);
      ASSERT_FALSE(as_sent.ok()) << ToString(version) << " cut at " << n;
      EXPECT_TRUE(as_sent.error() == ParseError::kTruncated || as_sent.error() == ParseError::kTooShort)
          << as_sent.message();
      // Even with a header rewritten to agree, the layout no longer adds up.
      // (Cutting exactly 8 bytes off a 4.1+ frame with a precision timestamp
      // is caught only by the zero end tag: the seeds' precision fields are
      // non-zero, so it is an error here; with an all-zero precision
      // timestamp the protocol itself could not tell.)
      testing::PatchPayloadSize(cut);
      EXPECT_FALSE(ParseFrameOfData(cut, version).ok()) << ToString(version) << " patched cut at " << n;
    }
  }
}

TEST(FrameRobustness, SingleByteCorruptionIsAnErrorOrReencodesIdentically) {
  std::size_t errors = 0;
  std::size_t decoded = 0;
  for (const auto& [version, datagram] : testing::SeedDatagrams()) {
    for (std::size_t i = 0; i < datagram.size(); ++i) {
      for (const uint8_t value : {uint8_t{0x00}, uint8_t{0x01}, uint8_t{0x7F}, uint8_t{0x80}, uint8_t{0xFF}}) {
        std::vector<uint8_t> bad = datagram;
        bad[i] = value;
        const ParseResult r = ParseFrameOfData(bad, version);
        if (!r.ok()) {
          ++errors;
          continue;
        }
        ++decoded;
        // Decoded: it must be exactly what the encoder writes for that frame.
        ASSERT_TRUE(r.value().other_counts.AllZero());
        EXPECT_EQ(EncodeFrameOfData(r.value(), version), bad) << ToString(version) << " byte " << i;
      }
    }
  }
  EXPECT_GT(errors, 0u);
  EXPECT_GT(decoded, 0u);
}

}  // namespace
}  // namespace rockex::natnet
