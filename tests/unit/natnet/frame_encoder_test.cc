// EncodeFrameOfData: exact bytes against hand-written vectors (3.1, 4.1),
// exact sizes, round trips through the parser for every supported version,
// and the inputs it refuses.
#include "natnet/frame_encoder.h"

#include <gtest/gtest.h>

#include <vector>

#include "natnet/frame_parser.h"

namespace rockex::natnet {
namespace {

Frame OneBodyFrame() {
  Frame f;
  f.frame_number = 0x01020304;
  RigidBody b;
  b.id = 3;
  b.position_m = {1.0f, 2.0f, -1.0f};
  b.orientation_xyzw = {0.0f, 0.0f, 0.0f, 1.0f};
  b.mean_error_m = 0.5f;
  b.params = kRigidBodyTrackingValid;
  f.rigid_bodies.push_back(b);
  f.timestamp_s = 1.5;
  f.camera_mid_exposure_ticks = 1000;
  f.camera_data_received_ticks = 2000;
  f.transmit_ticks = 3000;
  return f;
}

// What Motive streams for OneBodyFrame() with NatNet 3.1, written by hand.
const std::vector<uint8_t> kExpected31 = {
    0x07, 0x00, 0x74, 0x00,                          // message 7, payload 116
    0x04, 0x03, 0x02, 0x01,                          // frame number
    0x00, 0x00, 0x00, 0x00,                          // marker sets
    0x00, 0x00, 0x00, 0x00,                          // legacy markers
    0x01, 0x00, 0x00, 0x00,                          // 1 rigid body
    0x03, 0x00, 0x00, 0x00,                          //   id 3
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x00, 0x3F,                          //   mean error 0.5
    0x01, 0x00,                                      //   tracked
    0x00, 0x00, 0x00, 0x00,                          // skeletons
    0x00, 0x00, 0x00, 0x00,                          // labeled markers
    0x00, 0x00, 0x00, 0x00,                          // force plates
    0x00, 0x00, 0x00, 0x00,                          // devices
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // timecode, subframe
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0x3F,  // 1.5 s
    0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xB8, 0x0B, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00,                                      // frame params
    0x00, 0x00, 0x00, 0x00,                          // end of data
};

// The same frame with NatNet 4.1: a size after every count, assets section.
const std::vector<uint8_t> kExpected41 = {
    0x07, 0x00, 0x98, 0x00,                          // message 7, payload 152
    0x04, 0x03, 0x02, 0x01,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // marker sets: 0, 0 bytes
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // legacy markers: 0, 0 bytes
    0x01, 0x00, 0x00, 0x00, 0x26, 0x00, 0x00, 0x00,  // 1 rigid body, 38 bytes
    0x03, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0x80, 0xBF,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x00, 0x3F,
    0x01, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // skeletons
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // assets
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // labeled markers
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // force plates
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // devices
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0xF8, 0x3F,
    0xE8, 0x03, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xD0, 0x07, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0xB8, 0x0B, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00,
    0x00, 0x00, 0x00, 0x00,
};

const NatNetVersion kAllVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}, {5, 0}, {5, 9}};

TEST(FrameEncoder, MatchesHandWritten31Bytes) {
  EXPECT_EQ(EncodeFrameOfData(OneBodyFrame(), NatNetVersion{3, 1}), kExpected31);
  // 3.0 and 4.0 share the layout.
  EXPECT_EQ(EncodeFrameOfData(OneBodyFrame(), NatNetVersion{3, 0}), kExpected31);
  EXPECT_EQ(EncodeFrameOfData(OneBodyFrame(), NatNetVersion{4, 0}), kExpected31);
}

TEST(FrameEncoder, MatchesHandWritten41Bytes) {
  ASSERT_EQ(kExpected41.size(), 4u + 152u);
  EXPECT_EQ(EncodeFrameOfData(OneBodyFrame(), NatNetVersion{4, 1}), kExpected41);
  EXPECT_EQ(EncodeFrameOfData(OneBodyFrame(), NatNetVersion{5, 0}), kExpected41);
}

TEST(FrameEncoder, SizeGrowsBy38BytesPerBody) {
  Frame f = OneBodyFrame();
  f.rigid_bodies.assign(10, f.rigid_bodies[0]);
  EXPECT_EQ(EncodeFrameOfData(f, NatNetVersion{3, 1}).size(), 120u + 9u * 38u);
  EXPECT_EQ(EncodeFrameOfData(f, NatNetVersion{4, 1}).size(), 156u + 9u * 38u);
  f.rigid_bodies.clear();
  EXPECT_EQ(EncodeFrameOfData(f, NatNetVersion{3, 1}).size(), 120u - 38u);
}

TEST(FrameEncoder, RoundTripsEveryVersion) {
  for (const NatNetVersion v : kAllVersions) {
    for (int n_bodies : {0, 1, 10, 1000}) {
      Frame f;
      f.frame_number = 123456u + static_cast<uint32_t>(n_bodies);
      for (int i = 0; i < n_bodies; ++i) {
        RigidBody b;
        b.id = 100 + i;
        b.position_m = {0.1f * static_cast<float>(i), -2.5f, 3.25f};
        b.orientation_xyzw = {0.5f, -0.5f, 0.5f, 0.5f};
        b.mean_error_m = 1e-4f * static_cast<float>(i);
        b.params = (i % 3 == 0) ? 0 : kRigidBodyTrackingValid;
        f.rigid_bodies.push_back(b);
      }
      f.timecode = 0x0A0B0C0D;
      f.timecode_subframe = 7;
      f.timestamp_s = 12345.678901234;
      f.camera_mid_exposure_ticks = 0xFFFFFFFF00000001ull;
      f.camera_data_received_ticks = 2;
      f.transmit_ticks = 0x8000000000000000ull;
      f.params = kFrameRecording | kFrameTrackedModelsChanged;
      const ParseResult r = ParseFrameOfData(EncodeFrameOfData(f, v), v);
      ASSERT_TRUE(r.ok()) << ToString(v) << " bodies " << n_bodies << ": " << r.message();
      EXPECT_EQ(r.value(), f) << ToString(v) << " bodies " << n_bodies;
      if (v.HasSectionSizes()) {
        f.precision_timestamp = PrecisionTimestamp{1700000000u, 123u};
        const ParseResult rp = ParseFrameOfData(EncodeFrameOfData(f, v), v);
        ASSERT_TRUE(rp.ok()) << rp.message();
        EXPECT_EQ(rp.value(), f);
      }
    }
  }
}

TEST(FrameEncoder, RefusesWhatItCannotEncode) {
  Frame f = OneBodyFrame();
  EXPECT_THROW(EncodeFrameOfData(f, NatNetVersion{2, 10}), std::invalid_argument);
  EXPECT_THROW(EncodeFrameOfData(f, NatNetVersion{6, 0}), std::invalid_argument);
  f.other_counts.labeled_markers = 1;
  EXPECT_THROW(EncodeFrameOfData(f, NatNetVersion{3, 1}), std::invalid_argument);
  f = OneBodyFrame();
  f.precision_timestamp = PrecisionTimestamp{1, 2};
  EXPECT_THROW(EncodeFrameOfData(f, NatNetVersion{4, 0}), std::invalid_argument);
  EXPECT_NO_THROW(EncodeFrameOfData(f, NatNetVersion{4, 1}));
  f = OneBodyFrame();
  f.rigid_bodies.assign(ParseLimits::kMaxRigidBodies + 1, f.rigid_bodies[0]);
  EXPECT_THROW(EncodeFrameOfData(f, NatNetVersion{3, 1}), std::invalid_argument);
}

TEST(FrameEncoder, IntoReusesTheBuffer) {
  std::vector<uint8_t> out = {1, 2, 3};
  EncodeFrameOfDataInto(OneBodyFrame(), NatNetVersion{3, 1}, out);
  EXPECT_EQ(out, kExpected31);
}

}  // namespace
}  // namespace rockex::natnet
