// The recorded-CDR decoder against the bytes Cyclone itself serialises
// (local writer -> reader, dds_takecdr), field by field.
#include "estimator/cdr_reader.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "unit/estimator/local_cdr.h"

namespace rockex::estimator {
namespace {

using testing::LocalCdr;

TEST(CdrReader, DecodesCycloneBytesOfTheRigTypes) {
  LocalCdr cdr;
  rockex_RockPose pose{};
  pose.body_id = 3;
  pose.stamp_ns = 1234567890123;
  pose.frame_number = 42;
  pose.x_m = 0.5;
  pose.z_m = -0.01;
  pose.theta_rad = 0.25;
  pose.mean_error_m = 1e-4;
  pose.tracking_valid = true;
  rockex_RockPose p{};
  DecodeCdr(cdr.Serialise(pose), p);
  EXPECT_EQ(std::memcmp(&p, &pose, sizeof p), 0);

  rockex_BucketState b{};
  b.stamp_ns = 99;
  b.x_m = 0.3;
  b.z_m = 0.02;
  b.theta_rad = -0.1;
  b.vx_mps = 0.01;
  b.vz_mps = 0.02;
  b.omega_radps = 0.03;
  b.mode = rockex_BUCKET_HOLDING;
  b.active_command_id = 7;
  b.last_completed_command_id = 6;
  b.last_rejected_command_id = 5;
  std::strcpy(b.reason, "tracking error");
  rockex_BucketState bo{};
  DecodeCdr(cdr.Serialise(b), bo);
  EXPECT_EQ(bo.stamp_ns, 99);
  EXPECT_EQ(bo.theta_rad, -0.1);
  EXPECT_EQ(bo.omega_radps, 0.03);
  EXPECT_EQ(bo.mode, rockex_BUCKET_HOLDING);
  EXPECT_EQ(bo.active_command_id, 7u);
  EXPECT_EQ(bo.last_completed_command_id, 6u);
  EXPECT_EQ(bo.last_rejected_command_id, 5u);
  EXPECT_STREQ(bo.reason, "tracking error");

  rockex_BucketCommand c{};
  c.command_id = 11;
  c.kind = rockex_COMMAND_ABSOLUTE;
  c.dx_m = 0.42;
  c.dz_m = 0.01;
  c.dtheta_rad = 0.2;
  c.duration_s = 4.0;
  c.issued_ns = -5;
  std::strcpy(c.source, "optimizer");
  rockex_BucketCommand co{};
  DecodeCdr(cdr.Serialise(c), co);
  EXPECT_EQ(co.command_id, 11u);
  EXPECT_EQ(co.kind, rockex_COMMAND_ABSOLUTE);
  EXPECT_EQ(co.dx_m, 0.42);
  EXPECT_EQ(co.duration_s, 4.0);
  EXPECT_EQ(co.issued_ns, -5);
  EXPECT_STREQ(co.source, "optimizer");

  rockex_EpisodeEvent ev{};
  ev.episode = 4;
  ev.kind = rockex_EPISODE_END;
  ev.stamp_ns = 77;
  std::strcpy(ev.scenario, "flat");
  std::strcpy(ev.rock_id, "train_small");
  ev.rock_length_m = 0.12;
  ev.seed = 9;
  std::strcpy(ev.outcome, "success");
  rockex_EpisodeEvent eo{};
  DecodeCdr(cdr.Serialise(ev), eo);
  EXPECT_EQ(eo.episode, 4u);
  EXPECT_EQ(eo.kind, rockex_EPISODE_END);
  EXPECT_STREQ(eo.rock_id, "train_small");
  EXPECT_EQ(eo.rock_length_m, 0.12);
  EXPECT_EQ(eo.seed, 9u);
  EXPECT_STREQ(eo.outcome, "success");
}

TEST(CdrReader, RejectsTruncatedAndUnknownEncodings) {
  LocalCdr cdr;
  rockex_RockPose pose{};
  std::vector<uint8_t> bytes = cdr.Serialise(pose);
  rockex_RockPose p{};
  EXPECT_THROW(DecodeCdr(std::span<const uint8_t>(bytes.data(), bytes.size() - 9), p), CdrError);
  bytes[1] = 0x0a;
  EXPECT_THROW(DecodeCdr(bytes, p), CdrError);
  EXPECT_THROW(DecodeCdr(std::span<const uint8_t>(bytes.data(), 2), p), CdrError);
}

}  // namespace
}  // namespace rockex::estimator
