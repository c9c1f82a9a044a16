// RigCore without DDS: a reset begins an episode at the unchanged rig clock
// with a seq-0 pose report, ground truth and a mocap frame; a setpoint moves
// the bucket onto its target and is answered once, stamped with the rig
// clock; ground truth comes every N steps; jumps and non-finite setpoints
// are refused with a fault; bad resets change nothing; same seed and
// setpoints give identical truth, another seed does not.
#include "services/rig_sim/rig_core.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

namespace rockex::rig_sim {
namespace {

constexpr double kDt = 0.008;

// A setpoint to `target` over dt_s (the velocity is not used by the rig).
ArmSetpoint Sp(uint64_t seq, const sim::Pose2& target, double dt_s, bool last = false) {
  return ArmSetpoint{seq, ToArmPose(target), {}, dt_s, last};
}

RigConfig SmallRig() {
  RigConfig c;
  c.world = sim::SmallTestConfig();
  c.default_rock_x_m = 0.40;
  c.truth_every_steps = 5;
  // Shared by the tests of this binary (and across runs): settled soil is
  // computed once per seed.
  const auto dir = std::filesystem::temp_directory_path() / "rockex-rig_sim-unit-cache";
  std::filesystem::create_directories(dir);
  c.world.cache_dir = dir.string();
  return c;
}

ResetRequest SmallRequest(uint64_t seed = 3, uint32_t episode = 1) {
  ResetRequest r;
  r.episode = episode;
  r.rock_id = "train_small";
  r.seed = seed;
  return r;
}

TEST(RigCore, ResetBeginsAnEpisodeWithPoseReportTruthAndMocap) {
  RigCore rig(SmallRig());
  EXPECT_FALSE(rig.has_scene());
  EXPECT_THROW(rig.OnSetpoint(Sp(1, {}, kDt)), std::logic_error);
  const ResetOutcome r = rig.Reset(SmallRequest());
  ASSERT_EQ(r.status, kResetOk) << r.error;
  EXPECT_TRUE(rig.has_scene());
  EXPECT_EQ(r.begin.episode, 1u);
  EXPECT_EQ(r.begin.scenario, "flat");
  EXPECT_EQ(r.begin.rock_id, "train_small");
  EXPECT_NEAR(r.begin.rock_length_m, 0.10, 1e-12);
  EXPECT_EQ(r.begin.seed, 3u);
  // NaN placement: the rig's default rock x and the simulator's default bucket start.
  EXPECT_NEAR(r.truth.rock.x_m, 0.40, 0.01);
  EXPECT_NEAR(r.result.bucket_start.x_m, 0.40 - 0.30, 1e-12);
  EXPECT_EQ(r.truth.stamp_ns, 0);
  EXPECT_EQ(r.truth.episode, 1u);
  EXPECT_EQ(r.truth.rock.x_m, r.result.state.rock.x_m);
  EXPECT_EQ(r.pose_report.seq, 0u);
  EXPECT_FALSE(r.pose_report.fault);
  EXPECT_NEAR(r.pose_report.pose.x_m, r.result.bucket_start.x_m, 1e-6);  // Box2D keeps floats
  EXPECT_NEAR(r.pose_report.pose.z_m, r.result.bucket_start.z_m, 1e-6);
  ASSERT_TRUE(r.mocap);
  EXPECT_EQ(r.mocap->timestamp_s, 0.0);
}

TEST(RigCore, SetpointsStepAnswerOnceAndPublishTruthEveryNSteps) {
  RigCore rig(SmallRig());
  const ResetOutcome r = rig.Reset(SmallRequest());
  ASSERT_EQ(r.status, kResetOk);
  sim::Pose2 target = r.result.bucket_start;
  int truths = 0, frames = 0;
  for (uint64_t k = 1; k <= 12; ++k) {
    target.x_m += 0.001;
    target.theta_rad += 0.002;
    const StepOutcome s = rig.OnSetpoint(Sp(k + 100, target, kDt));
    EXPECT_EQ(s.feedback.seq, k + 100);
    EXPECT_FALSE(s.feedback.fault) << s.feedback.reason;
    EXPECT_EQ(s.feedback.stamp_ns, static_cast<int64_t>(k) * 8'000'000);
    EXPECT_NEAR(s.feedback.pose.x_m, target.x_m, 1e-6);
    EXPECT_NEAR(s.feedback.pose.z_m, target.z_m, 1e-6);
    EXPECT_NEAR(s.feedback.pose.theta_rad, target.theta_rad, 1e-6);
    if (s.truth) {
      ++truths;
      EXPECT_EQ(k % 5, 0u);
      EXPECT_EQ(s.truth->stamp_ns, s.feedback.stamp_ns);
      EXPECT_EQ(s.truth->bucket.x_m, s.feedback.pose.x_m);
    }
    if (s.mocap) {
      ++frames;
      EXPECT_EQ(s.mocap->timestamp_s, static_cast<double>(s.feedback.stamp_ns) / 1e9);
    }
  }
  EXPECT_EQ(truths, 2);
  EXPECT_EQ(frames, 11);  // floor(0.096 s * 120)
  EXPECT_EQ(rig.clock_ns(), 96'000'000);
  // A pose query (seq 0) moves nothing and does not advance the clock.
  const StepOutcome q = rig.OnSetpoint(Sp(0, {}, 0.0));
  EXPECT_EQ(q.feedback.seq, 0u);
  EXPECT_EQ(q.feedback.stamp_ns, 96'000'000);
  EXPECT_NEAR(q.feedback.pose.x_m, target.x_m, 1e-6);
  EXPECT_EQ(rig.clock_ns(), 96'000'000);
}

TEST(RigCore, RefusesJumpsAndNonFiniteSetpointsWithAFault) {
  RigConfig c = SmallRig();
  c.max_step_m = 0.01;
  c.max_step_rad = 0.05;
  RigCore rig(c);
  const ResetOutcome r = rig.Reset(SmallRequest());
  ASSERT_EQ(r.status, kResetOk);
  const sim::Pose2 start = r.result.bucket_start;

  // 2 cm jump: refused, the bucket holds still for dt (clock advances).
  StepOutcome s = rig.OnSetpoint(Sp(1, {start.x_m + 0.02, start.z_m, start.theta_rad}, kDt));
  EXPECT_TRUE(s.feedback.fault);
  EXPECT_EQ(s.feedback.seq, 1u);
  EXPECT_NE(s.feedback.reason.find("jump 0.0200 m > max step 0.0100 m"), std::string::npos) << s.feedback.reason;
  EXPECT_NEAR(s.feedback.pose.x_m, start.x_m, 1e-6);
  EXPECT_EQ(s.feedback.stamp_ns, 8'000'000);
  // Angle jump.
  s = rig.OnSetpoint(Sp(2, {start.x_m, start.z_m, start.theta_rad + 0.1}, kDt));
  EXPECT_TRUE(s.feedback.fault);
  EXPECT_NE(s.feedback.reason.find("rad > max step"), std::string::npos) << s.feedback.reason;
  EXPECT_NEAR(s.feedback.pose.theta_rad, start.theta_rad, 1e-6);
  // Non-finite pose and bad dt: refused, nothing advances.
  s = rig.OnSetpoint(Sp(3, {std::nan(""), start.z_m, 0.0}, kDt));
  EXPECT_TRUE(s.feedback.fault);
  EXPECT_NE(s.feedback.reason.find("non-finite"), std::string::npos);
  s = rig.OnSetpoint(Sp(4, start, 0.0));
  EXPECT_TRUE(s.feedback.fault);
  EXPECT_NE(s.feedback.reason.find("dt_s"), std::string::npos);
  EXPECT_EQ(rig.clock_ns(), 16'000'000);
  // Just inside the limit: accepted.
  s = rig.OnSetpoint(Sp(5, {start.x_m + 0.0099, start.z_m, start.theta_rad + 0.049}, kDt));
  EXPECT_FALSE(s.feedback.fault) << s.feedback.reason;
  EXPECT_NEAR(s.feedback.pose.x_m, start.x_m + 0.0099, 1e-6);
  EXPECT_EQ(rig.counters().faults, 4u);
}

// A setpoint sent before the driver saw a reset's pose report continues the
// old pose: it gets the pose report again, not a jump fault; once a setpoint
// is accepted, jumps are refused as before.
TEST(RigCore, SetpointInFlightAcrossAResetGetsThePoseAgain) {
  RigConfig c = SmallRig();
  c.max_step_m = 0.01;
  c.max_step_rad = 0.05;
  RigCore rig(c);
  ASSERT_EQ(rig.Reset(SmallRequest()).status, kResetOk);
  StepOutcome s = rig.OnSetpoint(Sp(1, ToPose2(rig.PoseReport().pose), kDt));
  ASSERT_FALSE(s.feedback.fault) << s.feedback.reason;
  const sim::Pose2 old = ToPose2(s.feedback.pose);
  ResetRequest moved = SmallRequest();
  moved.bucket_x_m = old.x_m + 0.05;  // the next episode starts the bucket 5 cm further on
  moved.bucket_z_m = old.z_m;
  moved.bucket_theta_rad = old.theta_rad;
  const ResetOutcome r = rig.Reset(moved);
  ASSERT_EQ(r.status, kResetOk) << r.error;
  const sim::Pose2 start = r.result.bucket_start;
  ASSERT_GT(std::hypot(start.x_m - old.x_m, start.z_m - old.z_m), 0.02);
  const int64_t clock = rig.clock_ns();

  s = rig.OnSetpoint(Sp(2, old, kDt));  // the driver still holds the old pose
  EXPECT_FALSE(s.feedback.fault) << s.feedback.reason;
  EXPECT_EQ(s.feedback.seq, 0u);
  EXPECT_NEAR(s.feedback.pose.x_m, start.x_m, 1e-6);
  EXPECT_EQ(rig.clock_ns(), clock);  // nothing stepped
  EXPECT_EQ(rig.counters().faults, 0u);

  s = rig.OnSetpoint(Sp(3, start, kDt));  // adopted
  EXPECT_FALSE(s.feedback.fault) << s.feedback.reason;
  EXPECT_EQ(s.feedback.seq, 3u);
  s = rig.OnSetpoint(Sp(4, old, kDt));  // now a jump like any other
  EXPECT_TRUE(s.feedback.fault);
  EXPECT_EQ(s.feedback.seq, 4u);
}

TEST(RigCore, BadResetChangesNothingAndResetKeepsTheRigClock) {
  RigCore rig(SmallRig());
  ASSERT_EQ(rig.Reset(SmallRequest(3, 1)).status, kResetOk);
  sim::Pose2 target = ToPose2(rig.PoseReport().pose);
  for (uint64_t k = 1; k <= 10; ++k) {
    target.x_m += 0.001;
    rig.OnSetpoint(Sp(k, target, kDt));
  }
  ResetRequest bad = SmallRequest(3, 2);
  bad.rock_id = "no_such_rock";
  const ResetOutcome b = rig.Reset(bad);
  EXPECT_EQ(b.status, kResetBadRequest);
  EXPECT_FALSE(b.error.empty());
  bad = SmallRequest(3, 2);
  bad.rock_x_m = 0.58;  // the 0.10 m rock would cross the 0.6 m pit's front wall
  EXPECT_EQ(rig.Reset(bad).status, kResetBadRequest);
  EXPECT_EQ(rig.episode(), 1u);
  EXPECT_NEAR(rig.PoseReport().pose.x_m, target.x_m, 1e-6);

  // A good reset with an explicit placement: begins episode 2 1 ms later on
  // the rig clock, so nothing of episode 2 shares a stamp with episode 1.
  ResetRequest q = SmallRequest(3, 2);
  q.rock_x_m = 0.35;
  q.bucket_x_m = 0.08;
  q.bucket_z_m = 0.10;
  q.bucket_theta_rad = 0.1;
  const ResetOutcome r = rig.Reset(q);
  ASSERT_EQ(r.status, kResetOk) << r.error;
  EXPECT_EQ(rig.episode(), 2u);
  EXPECT_EQ(r.begin.stamp_ns, 80'000'000 + RigCore::kResetClockStepNs);
  EXPECT_EQ(r.truth.stamp_ns, 80'000'000 + RigCore::kResetClockStepNs);
  EXPECT_EQ(r.pose_report.stamp_ns, 80'000'000 + RigCore::kResetClockStepNs);
  EXPECT_NEAR(r.pose_report.pose.x_m, 0.08, 1e-6);
  EXPECT_NEAR(r.pose_report.pose.z_m, 0.10, 1e-6);
  EXPECT_NEAR(r.pose_report.pose.theta_rad, 0.1, 1e-6);
  EXPECT_NEAR(r.truth.rock.x_m, 0.35, 0.01);
  EXPECT_TRUE(r.result.soil_from_cache);  // same seed and soil: cached
  // A frame of the new scene, 1 ms after the 80 ms step's frame.
  ASSERT_TRUE(r.mocap);
  EXPECT_DOUBLE_EQ(r.mocap->timestamp_s, 0.081);
  EXPECT_EQ(rig.rock_trajectory().size(), 1u);  // the new episode's path starts at the reset
}

std::vector<TruthOut> Episode(uint64_t seed) {
  RigConfig c = SmallRig();
  c.truth_every_steps = 1;
  RigCore rig(c);
  const ResetOutcome r = rig.Reset(SmallRequest(seed));
  EXPECT_EQ(r.status, kResetOk);
  std::vector<TruthOut> out{r.truth};
  sim::Pose2 target = r.result.bucket_start;
  for (uint64_t k = 1; k <= 60; ++k) {  // 0.48 s at 50 mm/s forward
    target.x_m += 0.05 * kDt;
    out.push_back(*rig.OnSetpoint(Sp(k, target, kDt)).truth);
  }
  return out;
}

TEST(RigCore, SameSeedAndSetpointsGiveIdenticalTruthAnotherSeedDoesNot) {
  const auto a = Episode(5), b = Episode(5), c = Episode(6);
  ASSERT_EQ(a.size(), b.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].rock.x_m, b[i].rock.x_m) << i;
    EXPECT_EQ(a[i].rock.z_m, b[i].rock.z_m) << i;
    EXPECT_EQ(a[i].rock.theta_rad, b[i].rock.theta_rad) << i;
    EXPECT_EQ(a[i].rock_clearance_m, b[i].rock_clearance_m) << i;
    differs = differs || a[i].rock.z_m != c[i].rock.z_m || a[i].rock.x_m != c[i].rock.x_m;
  }
  EXPECT_TRUE(differs);
}

// A pause in the setpoint stream (Idle) repeats the frame at the current rig
// time (same pose and noise, a new frame number) and changes nothing that
// follows: the same setpoints with and without pauses give the same truth
// and the same frames. A setpoint marked last (a command's end) gets a frame
// and an at-rest truth stamped at its end, wherever the mocap boundaries fall.
TEST(RigCore, IdleRepeatsTheFrameAndACommandsLastStepEndsWithFrameAndTruth) {
  RigConfig c = SmallRig();
  c.mocap.noise_m = 0.001;
  c.mocap.noise_rad = 0.01;
  auto run = [&](bool pauses) -> std::pair<std::vector<TruthOut>, std::vector<natnet::Frame>> {
    RigCore rig(c);
    const ResetOutcome r = rig.Reset(SmallRequest(4));
    std::vector<TruthOut> truth;
    std::vector<natnet::Frame> frames;
    sim::Pose2 target = r.result.bucket_start;
    for (uint64_t k = 1; k <= 30; ++k) {
      target.x_m += 0.05 * kDt;
      const bool last = k % 7 == 0;  // "commands" of 7 steps: 56 ms, ends off the 120 Hz grid and the truth period
      const StepOutcome out = rig.OnSetpoint(Sp(k, target, kDt, last));
      if (out.truth) truth.push_back(*out.truth);
      if (out.mocap) frames.push_back(*out.mocap);
      if (last) {
        EXPECT_TRUE(out.mocap && out.mocap->timestamp_s == rig.clock_ns() * 1e-9) << "no frame at the end of step " << k;
        EXPECT_TRUE(out.truth && out.truth->at_rest && out.truth->stamp_ns == rig.clock_ns()) << k;
      }
      if (pauses && last) {
        const StepOutcome a = rig.Idle(), b = rig.Idle();
        EXPECT_TRUE(a.mocap && b.mocap);
        if (!a.mocap || !b.mocap) continue;
        EXPECT_EQ(a.mocap->timestamp_s, rig.clock_ns() * 1e-9);
        EXPECT_EQ(b.mocap->timestamp_s, a.mocap->timestamp_s);
        EXPECT_GT(b.mocap->frame_number, a.mocap->frame_number);
        EXPECT_EQ(b.mocap->rigid_bodies.at(0).position_m, out.mocap->rigid_bodies.at(0).position_m)
            << "noise is a function of the stamp";
        EXPECT_FALSE(a.truth);
      }
    }
    return {truth, frames};
  };
  const auto [ta, fa] = run(false);
  const auto [tb, fb] = run(true);
  ASSERT_EQ(ta.size(), tb.size());
  for (std::size_t i = 0; i < ta.size(); ++i) {
    EXPECT_EQ(ta[i].stamp_ns, tb[i].stamp_ns) << i;
    EXPECT_EQ(ta[i].at_rest, tb[i].at_rest) << i;
    EXPECT_EQ(ta[i].rock.x_m, tb[i].rock.x_m) << i;
    EXPECT_EQ(ta[i].rock.theta_rad, tb[i].rock.theta_rad) << i;
  }
  EXPECT_EQ(ta.size(), 6u + 4u) << "every 5th step and the 4 command ends at 7, 14, 21, 28";
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) {
    EXPECT_EQ(fa[i].timestamp_s, fb[i].timestamp_s) << i;
    EXPECT_EQ(fa[i].rigid_bodies.at(0).position_m, fb[i].rigid_bodies.at(0).position_m) << i;
  }
}

TEST(RigCore, SoilProfileAfterEachResetAndAtTheEndOfEveryCommandOnly) {
  const RigConfig c = SmallRig();
  RigCore rig(c);
  const ResetOutcome r = rig.Reset(SmallRequest(4, 2));
  ASSERT_EQ(r.status, kResetOk);
  const double dx = c.world.pit.length_m / kSoilProfilePoints;
  auto expect_profile = [&](const SoilProfileOut& p, const char* when) {
    EXPECT_EQ(p.stamp_ns, rig.clock_ns()) << when;
    EXPECT_EQ(p.episode, 2u) << when;
    EXPECT_DOUBLE_EQ(p.dx_m, dx) << when;
    EXPECT_DOUBLE_EQ(p.x0_m, dx / 2) << when;
    EXPECT_EQ(p.height_m, rig.world().SurfaceProfile(p.x0_m, p.dx_m, kSoilProfilePoints)) << when;
  };
  expect_profile(r.soil, "reset");
  // Under the rock the soil is lower than the rock's top: the rock is not soil.
  const std::size_t under_rock = static_cast<std::size_t>(r.truth.rock.x_m / dx);
  EXPECT_LT(r.soil.height_m.at(under_rock), r.truth.rock.z_m + 0.05);
  sim::Pose2 target = r.result.bucket_start;
  int profiles = 0;
  for (uint64_t k = 1; k <= 21; ++k) {
    target.x_m += 0.05 * kDt;
    const bool last = k % 7 == 0;
    const StepOutcome out = rig.OnSetpoint(Sp(k, target, kDt, last));
    EXPECT_EQ(out.soil.has_value(), last) << "step " << k;
    if (out.soil) expect_profile(*out.soil, "end of command"), ++profiles;
  }
  EXPECT_EQ(profiles, 3);
}

TEST(RigCore, RejectsBadConfig) {
  RigConfig c = SmallRig();
  c.max_step_m = 0.0;
  EXPECT_THROW(RigCore{c}, std::invalid_argument);
  c = SmallRig();
  c.truth_every_steps = 0;
  EXPECT_THROW(RigCore{c}, std::invalid_argument);
  c = SmallRig();
  c.mocap.rate_hz = -1.0;
  EXPECT_THROW(RigCore{c}, std::invalid_argument);
}

}  // namespace
}  // namespace rockex::rig_sim
