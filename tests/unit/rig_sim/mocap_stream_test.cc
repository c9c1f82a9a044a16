// MocapStream: a frame per mocap period of rig time stamped at the end of the
// step it was taken at, no duplicate at one stamp, frame numbers that keep
// increasing across restarts, noise seeded per scenario with the configured statistics,
// dropouts at the configured rate, and timestamps that survive NatNet.
#include "services/rig_sim/mocap_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

#include "natnet/frame_encoder.h"
#include "natnet/frame_parser.h"
#include "natnet/rigid_body_pose.h"

namespace rockex::rig_sim {
namespace {

constexpr int64_t kServoNs = 8'000'000;  // 125 Hz

// Steps of kServoNs from 0 for n steps; the stamps of the frames produced.
std::vector<int64_t> FrameStamps(MocapStream& m, int n) {
  std::vector<int64_t> out;
  for (int k = 1; k <= n; ++k) {
    const int64_t t = k * kServoNs;
    if (auto f = m.AfterStep(t, sim::Pose2{0.5, 0.1, 0.2})) {
      EXPECT_EQ(f->timestamp_s, static_cast<double>(t) / 1e9);
      out.push_back(t);
    }
  }
  return out;
}

TEST(MocapStream, OneFramePerMocapPeriodOfRigTimeAtStepEnds) {
  MocapStream m(MocapConfig{});  // 120 Hz
  m.Restart(0, 0);
  const auto stamps = FrameStamps(m, 125);  // 1 s of rig time
  // Boundaries k/120 s, k = 1..120, each crossed by exactly one 8 ms step.
  ASSERT_EQ(stamps.size(), 120u);
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    const int64_t boundary_ns = static_cast<int64_t>(std::ceil((i + 1) * 1e9 / 120.0));
    // Stamped at the end of the step that crossed boundary i+1: within one servo period after it.
    EXPECT_GE(stamps[i], boundary_ns) << i;
    EXPECT_LT(stamps[i], boundary_ns + kServoNs) << i;
  }
  // Whole seconds (where 1 s commands end) are boundaries.
  EXPECT_EQ(stamps.back(), 1'000'000'000);
  EXPECT_EQ(m.counters().frames, 120u);
}

TEST(MocapStream, SlowerMocapThanServoGivesMocapRate) {
  MocapConfig c;
  c.rate_hz = 50.0;
  MocapStream m(c);
  m.Restart(0, 0);
  const auto stamps = FrameStamps(m, 250);  // 2 s
  EXPECT_EQ(stamps.size(), 100u);
  EXPECT_EQ(stamps[0], 24'000'000);  // first step ending at or after 20 ms
}

TEST(MocapStream, FasterMocapThanServoGivesOneFramePerStep) {
  MocapConfig c;
  c.rate_hz = 500.0;
  MocapStream m(c);
  m.Restart(0, 0);
  EXPECT_EQ(FrameStamps(m, 125).size(), 125u);
}

TEST(MocapStream, FlushSendsOncePerStampAndFrameNumbersKeepIncreasing) {
  MocapStream m(MocapConfig{});
  m.Restart(0, 0);
  auto a = m.Flush(0, {});
  ASSERT_TRUE(a);
  EXPECT_FALSE(m.Flush(0, {}));  // already sent at t = 0
  // Step to 8 ms: no boundary (1/120 s = 8.33 ms) -> no frame; a flush then gives one.
  EXPECT_FALSE(m.AfterStep(kServoNs, {}));
  auto b = m.Flush(kServoNs, {});
  ASSERT_TRUE(b);
  EXPECT_EQ(b->timestamp_s, 0.008);
  // The 16 ms step crosses 8.33 ms: a frame.
  auto c = m.AfterStep(2 * kServoNs, {});
  ASSERT_TRUE(c);
  // Reset at the same rig time: the flush is not repeated, and numbers
  // continue. Boundaries now count from the reset: 8 ms after it none is
  // crossed, 16 ms after it 8.33 ms is.
  m.Restart(2 * kServoNs, 1);
  EXPECT_FALSE(m.Flush(2 * kServoNs, {}));
  EXPECT_FALSE(m.AfterStep(3 * kServoNs, {}));
  auto d = m.AfterStep(4 * kServoNs, {});
  ASSERT_TRUE(d);
  EXPECT_EQ(a->frame_number, 1u);
  EXPECT_EQ(b->frame_number, 2u);
  EXPECT_EQ(c->frame_number, 3u);
  EXPECT_EQ(d->frame_number, 4u);
}

TEST(MocapStream, NoiseHasTheConfiguredStatisticsThroughTheCalibration) {
  MocapConfig c;
  c.noise_m = 0.001;
  c.noise_rad = 0.01;
  c.rate_hz = 1000.0;
  c.seed = 7;
  MocapStream m(c);
  m.Restart(0, 3);
  const sim::Pose2 rock{0.62, 0.09, 0.3};
  const int n = 4000;
  double sx = 0, sz = 0, st = 0, sxx = 0, szz = 0, stt = 0, sxz = 0;
  for (int k = 1; k <= n; ++k) {
    auto f = m.AfterStep(k * 1'000'000LL, rock);
    ASSERT_TRUE(f);
    ASSERT_EQ(f->rigid_bodies.size(), 1u);
    EXPECT_TRUE(f->rigid_bodies[0].tracking_valid());
    const natnet::PlanarPose p = natnet::ToPlanarPose(f->rigid_bodies[0], c.calibration);
    const double ex = p.x_m - rock.x_m, ez = p.z_m - rock.z_m, et = p.theta_rad - rock.theta_rad;
    sx += ex, sz += ez, st += et;
    sxx += ex * ex, szz += ez * ez, stt += et * et, sxz += ex * ez;
  }
  // Means within 4 standard errors (sigma / sqrt(n) = 1.6e-5 m, 1.6e-4 rad).
  EXPECT_NEAR(sx / n, 0.0, 4 * 0.001 / std::sqrt(n));
  EXPECT_NEAR(sz / n, 0.0, 4 * 0.001 / std::sqrt(n));
  EXPECT_NEAR(st / n, 0.0, 4 * 0.01 / std::sqrt(n));
  // Std devs within 5 % (the sample std's relative error is 1/sqrt(2n) = 1.1 %),
  // the float transport adds ~1e-7 m.
  EXPECT_NEAR(std::sqrt(sxx / n), 0.001, 5e-5);
  EXPECT_NEAR(std::sqrt(szz / n), 0.001, 5e-5);
  EXPECT_NEAR(std::sqrt(stt / n), 0.01, 5e-4);
  // x and z independent: correlation within 4 / sqrt(n).
  EXPECT_NEAR(sxz / std::sqrt(sxx * szz), 0.0, 4.0 / std::sqrt(n));
}

TEST(MocapStream, NoiseIsAFunctionOfSeedKeyAndStamp) {
  MocapConfig c;
  c.noise_m = 0.001;
  c.dropout_prob = 0.3;
  MocapStream a(c), b(c);
  a.Restart(0, 0);
  b.Restart(0, 0);
  // b gets extra flushes in between (idle flushes depend on wall time): the
  // frames at the common stamps are identical all the same.
  for (int k = 1; k <= 50; ++k) {
    auto fa = a.AfterStep(k * kServoNs, {0.5, 0.1, 0.0});
    if (k % 7 == 0) b.Flush((k - 1) * kServoNs, {0.5, 0.1, 0.0});
    auto fb = b.AfterStep(k * kServoNs, {0.5, 0.1, 0.0});
    ASSERT_EQ(fa.has_value(), fb.has_value());
    if (fa) {
      EXPECT_EQ(fa->rigid_bodies, fb->rigid_bodies) << k;
    }
  }
  MocapConfig c2 = c;
  c2.seed = 2;
  MocapStream d(c2);
  d.Restart(0, 0);
  MocapStream e(c);
  e.Restart(0, 1);  // another key (another scenario)
  const auto f0 = MocapStream(c).Flush(kServoNs, {0.5, 0.1, 0.0});
  const auto fd = d.Flush(kServoNs, {0.5, 0.1, 0.0});
  const auto fe = e.Flush(kServoNs, {0.5, 0.1, 0.0});
  EXPECT_NE(f0->rigid_bodies[0].position_m, fd->rigid_bodies[0].position_m);
  EXPECT_NE(f0->rigid_bodies[0].position_m, fe->rigid_bodies[0].position_m);
}

// The rig clock runs on across resets, so one episode can start at any rig
// time (after shorter or longer episodes before it, on another rig of a
// parallel campaign): its frames, which steps carry one and their noise, are
// the same, only their stamps are shifted.
TEST(MocapStream, AnEpisodeStreamsTheSameFramesWhateverRigTimeItStartsAt) {
  MocapConfig c;
  c.noise_m = 0.001;
  c.noise_rad = 0.01;
  c.dropout_prob = 0.2;
  MocapStream early(c), late(c);
  const int64_t t_early = 5 * kServoNs + 1'000'000;             // a reset advances the clock by 1 ms
  const int64_t t_late = 12345 * kServoNs + 3 * 1'000'000 + 17;  // any other phase of the 120 Hz grid
  early.Restart(t_early, 4);
  late.Restart(t_late, 4);
  int frames = 0;
  for (int k = 0; k <= 200; ++k) {
    const sim::Pose2 rock{0.5 + 1e-4 * k, 0.1, 0.01 * k};
    auto fa = k == 0 ? std::optional(early.Force(t_early, rock)) : early.AfterStep(t_early + k * kServoNs, rock);
    auto fb = k == 0 ? std::optional(late.Force(t_late, rock)) : late.AfterStep(t_late + k * kServoNs, rock);
    ASSERT_EQ(fa.has_value(), fb.has_value()) << k;
    if (!fa) continue;
    ++frames;
    EXPECT_EQ(fa->rigid_bodies, fb->rigid_bodies) << k;
    EXPECT_EQ(static_cast<int64_t>(fb->camera_mid_exposure_ticks - fa->camera_mid_exposure_ticks), t_late - t_early);
  }
  EXPECT_EQ(frames, 1 + 192);  // the reset's frame, then 24 of every 25 steps
}

TEST(MocapStream, DropoutsClearTrackingAtTheConfiguredRate) {
  MocapConfig c;
  c.dropout_prob = 0.2;
  c.rate_hz = 1000.0;
  MocapStream m(c);
  m.Restart(0, 0);
  const int n = 4000;
  int lost = 0;
  for (int k = 1; k <= n; ++k) {
    auto f = m.AfterStep(k * 1'000'000LL, {0.5, 0.1, 0.0});
    ASSERT_TRUE(f);
    if (!f->rigid_bodies[0].tracking_valid()) ++lost;
  }
  // Binomial: 0.2 +- 4 sqrt(0.2 * 0.8 / n) = 0.2 +- 0.025.
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.2, 0.025);
  EXPECT_EQ(m.counters().dropouts, static_cast<uint64_t>(lost));
}

TEST(MocapStream, TimestampAndPoseSurviveNatNetEncoding) {
  MocapConfig c;
  c.body_id = 5;
  MocapStream m(c);
  const int64_t t = 123'456'000'000'000LL;  // 1.4 days of rig time
  m.Restart(t - 2 * kServoNs, 0);            // t is 16 ms into the episode: past its first 120 Hz boundary
  auto f = m.AfterStep(t, {0.61, 0.095, -0.4});
  ASSERT_TRUE(f);
  for (const char* v : {"3.0", "4.1"}) {
    const auto version = natnet::ParseNatNetVersion(v);
    const auto parsed = natnet::ParseFrameOfData(natnet::EncodeFrameOfData(*f, version), version);
    ASSERT_TRUE(parsed.ok()) << v;
    EXPECT_EQ(std::llround(parsed.value().timestamp_s * 1e9), t) << v;
    const natnet::RigidBody* body = parsed.value().FindRigidBody(5);
    ASSERT_NE(body, nullptr);
    const natnet::PlanarPose p = natnet::ToPlanarPose(*body, c.calibration);
    EXPECT_NEAR(p.x_m, 0.61, 1e-6);
    EXPECT_NEAR(p.z_m, 0.095, 1e-6);
    EXPECT_NEAR(p.theta_rad, -0.4, 1e-5);
  }
}

TEST(MocapStream, RejectsBadConfig) {
  MocapConfig c;
  c.rate_hz = 0.0;
  EXPECT_THROW(MocapStream{c}, std::invalid_argument);
  c = MocapConfig{};
  c.noise_m = -1e-3;
  EXPECT_THROW(MocapStream{c}, std::invalid_argument);
  c = MocapConfig{};
  c.dropout_prob = 1.5;
  EXPECT_THROW(MocapStream{c}, std::invalid_argument);
}

}  // namespace
}  // namespace rockex::rig_sim
