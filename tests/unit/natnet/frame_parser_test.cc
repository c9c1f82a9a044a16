// ParseFrameOfData against byte vectors written by hand from the NatNet
// layout (not produced by our encoder), for NatNet 3.1 and 4.1.
#include "natnet/frame_parser.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace rockex::natnet {
namespace {

constexpr NatNetVersion kV31{3, 1, 0, 0};
constexpr NatNetVersion kV41{4, 1, 0, 0};

// NatNet 3.1 frame: 1 marker set "ab" with 1 marker, no legacy markers,
// 1 rigid body, no skeletons, 1 labeled marker, no force plates / devices.
const std::vector<uint8_t> kFrame31 = {
    0x07, 0x00, 0xA1, 0x00,              // message 7, payload 161 bytes
    0x2A, 0x00, 0x00, 0x00,              // frame number 42
    0x01, 0x00, 0x00, 0x00,              // 1 marker set
    0x61, 0x62, 0x00,                    //   name "ab"
    0x01, 0x00, 0x00, 0x00,              //   1 marker
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0xBF,  // (1, 2, -1)
    0x00, 0x00, 0x00, 0x00,              // 0 legacy markers
    0x01, 0x00, 0x00, 0x00,              // 1 rigid body
    0x07, 0x00, 0x00, 0x00,              //   id 7
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x80, 0xBF,  // pos (0.5, 0.25, -1)
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00,  // quat x=0, y=0.5, z=0
    0x00, 0x00, 0x80, 0x3F,              //   w = 1 (not normalised: the parser does not judge)
    0x00, 0x00, 0x80, 0x3E,              //   mean error 0.25
    0x01, 0x00,                          //   params: tracking valid
    0x00, 0x00, 0x00, 0x00,              // 0 skeletons
    0x01, 0x00, 0x00, 0x00,              // 1 labeled marker
    0x02, 0x00, 0x01, 0x00,              //   id 0x00010002
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x3F,  // (1, 1, 1)
    0x00, 0x00, 0x00, 0x3F,              //   size 0.5
    0x00, 0x00,                          //   params
    0x00, 0x00, 0x80, 0x3E,              //   residual 0.25
    0x00, 0x00, 0x00, 0x00,              // 0 force plates
    0x00, 0x00, 0x00, 0x00,              // 0 devices
    0x04, 0x03, 0x02, 0x01,              // timecode 0x01020304
    0x05, 0x00, 0x00, 0x00,              // subframe 5
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0x3F,  // timestamp 1.5 s
    0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // mid-exposure 1000
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // data received 2000
    0xB8, 0x0B, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // transmit 3000
    0x02, 0x00,                          // frame params: tracked models changed
    0x00, 0x00, 0x00, 0x00,              // end of data
};

// NatNet 4.1 frame: same content plus an int32 byte size after every count,
// and an assets section (1 asset: 1 rigid body, 1 marker) after skeletons.
const std::vector<uint8_t> kFrame41 = {
    0x07, 0x00, 0x11, 0x01,              // message 7, payload 273 bytes
    0x2A, 0x00, 0x00, 0x00,              // frame number 42
    0x01, 0x00, 0x00, 0x00,              // 1 marker set
    0x13, 0x00, 0x00, 0x00,              //   19 bytes
    0x61, 0x62, 0x00,                    //   name "ab"
    0x01, 0x00, 0x00, 0x00,              //   1 marker
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0xBF,
    0x00, 0x00, 0x00, 0x00,              // 0 legacy markers
    0x00, 0x00, 0x00, 0x00,              //   0 bytes
    0x01, 0x00, 0x00, 0x00,              // 1 rigid body
    0x26, 0x00, 0x00, 0x00,              //   38 bytes
    0x07, 0x00, 0x00, 0x00,              //   id 7
    0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0x80, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x3F, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x80, 0x3E,
    0x00, 0x00,                          //   params: NOT tracked
    0x00, 0x00, 0x00, 0x00,              // 0 skeletons
    0x00, 0x00, 0x00, 0x00,              //   0 bytes
    0x01, 0x00, 0x00, 0x00,              // 1 asset
    0x4C, 0x00, 0x00, 0x00,              //   76 bytes
    0x09, 0x00, 0x00, 0x00,              //   asset id 9
    0x01, 0x00, 0x00, 0x00,              //   1 rigid body (38 bytes)
    0x63, 0x00, 0x00, 0x00,              //     id 99
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x00, 0x00,
    0x01, 0x00,
    0x01, 0x00, 0x00, 0x00,              //   1 marker (26 bytes)
    0x01, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00,
    0x00, 0x00,
    0x00, 0x00, 0x00, 0x00,
    0x01, 0x00, 0x00, 0x00,              // 1 labeled marker
    0x1A, 0x00, 0x00, 0x00,              //   26 bytes
    0x02, 0x00, 0x01, 0x00,
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x00, 0x3F,
    0x00, 0x00,
    0x00, 0x00, 0x80, 0x3E,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 0 force plates, 0 bytes
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // 0 devices, 0 bytes
    0x04, 0x03, 0x02, 0x01,
    0x05, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0x3F,
    0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xB8, 0x0B, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x01, 0x00,                          // frame params: recording
    0x00, 0x00, 0x00, 0x00,
};

std::vector<uint8_t> WithPrecisionTimestamp41() {
  // Insert seconds = 100, fraction = 0x80000000 before params (the last 6
  // bytes) and grow the header's payload size by 8.
  std::vector<uint8_t> bytes = kFrame41;
  const std::vector<uint8_t> precision = {0x64, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80};
  bytes.insert(bytes.end() - 6, precision.begin(), precision.end());
  const uint16_t payload = static_cast<uint16_t>(bytes.size() - 4);
  bytes[2] = static_cast<uint8_t>(payload & 0xFF);
  bytes[3] = static_cast<uint8_t>(payload >> 8);
  return bytes;
}

TEST(FrameParser, HandBuiltVectorsHaveTheLengthsTheirHeadersClaim) {
  ASSERT_EQ(kFrame31.size(), 4u + 161u);
  ASSERT_EQ(kFrame41.size(), 4u + 273u);
}

TEST(FrameParser, Decodes31HandBuiltFrame) {
  const ParseResult result = ParseFrameOfData(kFrame31, kV31);
  ASSERT_TRUE(result.ok()) << result.message();
  const Frame& f = result.value();
  EXPECT_EQ(f.frame_number, 42u);
  EXPECT_EQ(f.other_counts.marker_sets, 1);
  EXPECT_EQ(f.other_counts.labeled_markers, 1);
  EXPECT_EQ(f.other_counts.assets, 0);
  ASSERT_EQ(f.rigid_bodies.size(), 1u);
  const RigidBody& b = f.rigid_bodies[0];
  EXPECT_EQ(b.id, 7);
  EXPECT_EQ(b.position_m, (std::array<float, 3>{0.5f, 0.25f, -1.0f}));
  EXPECT_EQ(b.orientation_xyzw, (std::array<float, 4>{0.0f, 0.5f, 0.0f, 1.0f}));
  EXPECT_EQ(b.mean_error_m, 0.25f);
  EXPECT_TRUE(b.tracking_valid());
  EXPECT_EQ(f.timecode, 0x01020304u);
  EXPECT_EQ(f.timecode_subframe, 5u);
  EXPECT_EQ(f.timestamp_s, 1.5);
  EXPECT_EQ(f.camera_mid_exposure_ticks, 1000u);
  EXPECT_EQ(f.camera_data_received_ticks, 2000u);
  EXPECT_EQ(f.transmit_ticks, 3000u);
  EXPECT_FALSE(f.precision_timestamp.has_value());
  EXPECT_EQ(f.params, kFrameTrackedModelsChanged);
  EXPECT_EQ(f.FindRigidBody(7), &f.rigid_bodies[0]);
  EXPECT_EQ(f.FindRigidBody(8), nullptr);
}

TEST(FrameParser, Decodes41HandBuiltFrameWithAssets) {
  const ParseResult result = ParseFrameOfData(kFrame41, kV41);
  ASSERT_TRUE(result.ok()) << result.message();
  const Frame& f = result.value();
  EXPECT_EQ(f.frame_number, 42u);
  EXPECT_EQ(f.other_counts.assets, 1);
  EXPECT_EQ(f.other_counts.marker_sets, 1);
  ASSERT_EQ(f.rigid_bodies.size(), 1u);  // asset rigid bodies are not frame rigid bodies
  EXPECT_EQ(f.rigid_bodies[0].id, 7);
  EXPECT_FALSE(f.rigid_bodies[0].tracking_valid());
  EXPECT_EQ(f.timestamp_s, 1.5);
  EXPECT_EQ(f.transmit_ticks, 3000u);
  EXPECT_FALSE(f.precision_timestamp.has_value());
  EXPECT_EQ(f.params, kFrameRecording);
}

TEST(FrameParser, Decodes41OptionalPrecisionTimestamp) {
  const ParseResult result = ParseFrameOfData(WithPrecisionTimestamp41(), kV41);
  ASSERT_TRUE(result.ok()) << result.message();
  ASSERT_TRUE(result.value().precision_timestamp.has_value());
  EXPECT_EQ(result.value().precision_timestamp->seconds, 100u);
  EXPECT_EQ(result.value().precision_timestamp->fraction, 0x80000000u);
  EXPECT_EQ(result.value().params, kFrameRecording);
}

TEST(FrameParser, FiveXDecodesLike41) {
  for (const NatNetVersion v : {NatNetVersion{4, 2}, NatNetVersion{4, 4}, NatNetVersion{5, 0}, NatNetVersion{5, 3}}) {
    const ParseResult result = ParseFrameOfData(kFrame41, v);
    ASSERT_TRUE(result.ok()) << ToString(v) << ": " << result.message();
    EXPECT_EQ(result.value().other_counts.assets, 1);
  }
}

TEST(FrameParser, WrongVersionLayoutIsAnErrorNotAMisparse) {
  // 4.1 bytes read as 3.1 and vice versa, and 3.1 bytes as 4.0/3.0 (same layout: ok).
  EXPECT_FALSE(ParseFrameOfData(kFrame41, kV31).ok());
  EXPECT_FALSE(ParseFrameOfData(kFrame31, kV41).ok());
  EXPECT_FALSE(ParseFrameOfData(kFrame31, NatNetVersion{5, 0}).ok());
  EXPECT_TRUE(ParseFrameOfData(kFrame31, NatNetVersion{4, 0}).ok());
  EXPECT_TRUE(ParseFrameOfData(kFrame31, NatNetVersion{3, 0}).ok());
  // A 3.x precision timestamp does not exist: 8 extra bytes are unused payload.
  std::vector<uint8_t> extra = kFrame31;
  extra.insert(extra.end() - 6, 8, 0);
  extra[2] = static_cast<uint8_t>((extra.size() - 4) & 0xFF);
  const ParseResult r = ParseFrameOfData(extra, kV31);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error(), ParseError::kUnusedPayload) << r.message();
}

TEST(FrameParser, HeaderErrors) {
  std::vector<uint8_t> bytes = kFrame31;
  EXPECT_EQ(ParseFrameOfData(std::span(bytes).first(3), kV31).error(), ParseError::kTooShort);
  EXPECT_EQ(ParseFrameOfData(std::span(bytes).first(100), kV31).error(), ParseError::kTruncated);
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(ParseFrameOfData(longer, kV31).error(), ParseError::kTrailingBytes);
  std::vector<uint8_t> other = bytes;
  other[0] = 5;  // NAT_MODELDEF
  const ParseResult r = ParseFrameOfData(other, kV31);
  EXPECT_EQ(r.error(), ParseError::kNotFrameOfData);
  EXPECT_EQ(r.status().value, 5);
  std::vector<uint8_t> huge(kMaxDatagramBytes + 1, 0);
  EXPECT_EQ(ParseFrameOfData(huge, kV31).error(), ParseError::kOversized);
  EXPECT_EQ(ParseFrameOfData(bytes, NatNetVersion{2, 10}).error(), ParseError::kUnsupportedVersion);
  EXPECT_EQ(ParseFrameOfData(bytes, NatNetVersion{6, 0}).error(), ParseError::kUnsupportedVersion);
}

TEST(FrameParser, GarbageCountsAreRangeErrorsWithTheirValue) {
  std::vector<uint8_t> bytes = kFrame31;
  // Rigid-body count (byte 35) = 0x7FFFFFFF.
  bytes[35] = 0xFF; bytes[36] = 0xFF; bytes[37] = 0xFF; bytes[38] = 0x7F;
  ParseResult r = ParseFrameOfData(bytes, kV31);
  ASSERT_EQ(r.error(), ParseError::kCountOutOfRange) << r.message();
  EXPECT_EQ(r.status().value, 0x7FFFFFFF);
  EXPECT_EQ(r.status().offset, 35u);
  // Negative count.
  bytes[38] = 0xFF;
  r = ParseFrameOfData(bytes, kV31);
  EXPECT_EQ(r.error(), ParseError::kCountOutOfRange);
  EXPECT_EQ(r.status().value, -1);
  // Within limits but more bodies than bytes: out of data, before any allocation.
  bytes[35] = 0x64; bytes[36] = 0; bytes[37] = 0; bytes[38] = 0;  // 100 bodies
  r = ParseFrameOfData(bytes, kV31);
  EXPECT_EQ(r.error(), ParseError::kOutOfData) << r.message();
}

TEST(FrameParser, SectionSizeMismatchIsDetected) {
  std::vector<uint8_t> bytes = kFrame41;
  bytes[47] = 0x27;  // rigid-body section (size field at byte 47) claims 39 bytes instead of 38
  const ParseResult r = ParseFrameOfData(bytes, kV41);
  ASSERT_EQ(r.error(), ParseError::kSectionSizeMismatch) << r.message();
  EXPECT_EQ(r.status().value, 39);
  EXPECT_EQ(r.status().offset, 47u);
}

TEST(FrameParser, UnterminatedNameIsBadString) {
  std::vector<uint8_t> bytes = kFrame31;
  bytes[14] = 'c';  // overwrite the NUL of "ab": the name runs into the marker count
  // No NUL within 256 bytes? The next zero byte is in the marker count, so it
  // still terminates; then the layout no longer adds up.
  EXPECT_FALSE(ParseFrameOfData(bytes, kV31).ok());
  // A name of 300 non-zero bytes is a bad string.
  std::vector<uint8_t> long_name = {0x07, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00};
  long_name.insert(long_name.end(), 300, 'x');
  long_name.insert(long_name.end(), 60, 0);
  long_name[2] = static_cast<uint8_t>((long_name.size() - 4) & 0xFF);
  long_name[3] = static_cast<uint8_t>((long_name.size() - 4) >> 8);
  const ParseResult r = ParseFrameOfData(long_name, kV31);
  EXPECT_EQ(r.error(), ParseError::kBadString) << r.message();
  EXPECT_EQ(r.status().offset, 12u);
}

TEST(FrameParser, NonZeroEndTagIsAnError) {
  std::vector<uint8_t> bytes = kFrame31;
  bytes.back() = 0x01;
  const ParseResult r = ParseFrameOfData(bytes, kV31);
  ASSERT_EQ(r.error(), ParseError::kBadEndTag) << r.message();
  EXPECT_EQ(r.status().offset, bytes.size() - 4);
  EXPECT_EQ(r.status().value, 0x01000000);
}

TEST(FrameParser, ValueOnErrorThrowsAndDescribeNamesTheField) {
  const ParseResult r = ParseFrameOfData(std::span(kFrame31).first(100), kV31);
  EXPECT_THROW(r.value(), std::logic_error);
  EXPECT_NE(r.message().find("truncated"), std::string::npos);
  EXPECT_NE(r.message().find("161"), std::string::npos);
  EXPECT_STREQ(ToString(ParseError::kSectionSizeMismatch), "section_size_mismatch");
}

}  // namespace
}  // namespace rockex::natnet
