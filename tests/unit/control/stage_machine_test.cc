// Tests for the Fig. 3 stage machine with the model-based ENGAGE policy: the
// stage sequence, the commands it issues, and every STOP / FAILED path.
#include "control/stage_machine.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control/model_engage.h"
#include "unit/control/analytic_predictors.h"

namespace rockex::control {
namespace {

ControllerInputs Inputs(double x_rb, double z_rb, double bucket_x = 1.0, double bucket_z = 0.2) {
  ControllerInputs in;
  in.has_estimate = true;
  in.estimate = RockState(x_rb, z_rb, 0.0, 0.0, 0.15);
  in.has_bucket = true;
  in.bucket = {bucket_x, bucket_z, 0.0};
  return in;
}

class StageMachineTest : public ::testing::Test {
 protected:
  testing::StillRockPredictor model_{1e-8};
  CaptureOptimizer optimizer_{model_, {}};
  StageMachineConfig config_;
  std::unique_ptr<StageMachine> Make() { return MakeModelController(optimizer_, config_); }
};

// Full episode: APPROACH to the offset, ENGAGE toward the rock with dL_max steps, SCOOP moves, DONE.
TEST_F(StageMachineTest, RunsTheThreeStages) {
  auto sm = Make();
  EXPECT_EQ(sm->stage(), Stage::kIdle);
  // Rock 0.25 m ahead, 0.03 m above the capture point: target capture point = rock - (0.08, 0).
  Decision d = sm->Next(Inputs(0.25, 0.03, 1.0, 0.2));
  EXPECT_EQ(d.stage, Stage::kApproach);
  ASSERT_EQ(d.command.kind, MoveKind::kAbsolute);
  EXPECT_NEAR(d.command.dx_m, 1.0 + 0.25 - 0.08, 1e-12);
  EXPECT_NEAR(d.command.dz_m, 0.2 + 0.03, 1e-12);
  EXPECT_NEAR(d.command.duration_s, 4.0, 0.0);
  // Reached: x_rb = 0.085 (within 0.01 of 0.08): engage at once, moving dL_max toward the rock.
  d = sm->Next(Inputs(0.085, 0.004));
  EXPECT_EQ(d.stage, Stage::kEngage);
  ASSERT_EQ(d.command.kind, MoveKind::kRelative);
  ASSERT_TRUE(d.optimization.has_value());
  EXPECT_NEAR(std::hypot(d.command.dx_m, d.command.dz_m), 0.02, 1e-6);
  EXPECT_NEAR(std::atan2(d.command.dz_m, d.command.dx_m), std::atan2(0.004, 0.085), 1e-4);
  EXPECT_NEAR(d.command.duration_s, 1.0, 0.0);
  EXPECT_LE(d.optimization->predict_calls, 5);
  EXPECT_NEAR(d.r_r_m, std::hypot(0.085, 0.004), 1e-12);
  // Simulate the still rock: each step takes 0.02 m off the distance until r_R < r_S = 0.03.
  double x = 0.085 - d.command.dx_m, z = 0.004 - d.command.dz_m;
  int engage_steps = 1;
  while (std::hypot(x, z) >= 0.03) {
    d = sm->Next(Inputs(x, z));
    ASSERT_EQ(d.stage, Stage::kEngage);
    x -= d.command.dx_m;
    z -= d.command.dz_m;
    ++engage_steps;
    ASSERT_LT(engage_steps, 10);
  }
  EXPECT_EQ(engage_steps, 3);  // 0.0851 -> 0.0651 -> 0.0451 -> 0.0251
  for (size_t i = 0; i < config_.scoop_moves.size(); ++i) {
    d = sm->Next(Inputs(x, z));
    EXPECT_EQ(d.stage, Stage::kScoop);
    EXPECT_EQ(d.command.kind, MoveKind::kRelative);
    EXPECT_NEAR(d.command.dtheta_rad, config_.scoop_moves[i].dtheta_rad, 0.0);
  }
  d = sm->Next(Inputs(x, z));
  EXPECT_EQ(d.stage, Stage::kDone);
  EXPECT_EQ(d.command.kind, MoveKind::kNone);
  EXPECT_EQ(sm->Next(Inputs(x, z)).stage, Stage::kDone);
  sm->Reset();
  EXPECT_EQ(sm->stage(), Stage::kIdle);
}

// A stale estimate gives STOP (never a motion), and FAILED after max_stale_steps.
TEST_F(StageMachineTest, StaleEstimateStopsThenFails) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  ControllerInputs in = Inputs(0.08, 0.0);
  in.estimate_stale = true;
  for (int i = 0; i < config_.max_stale_steps; ++i) {
    const Decision d = sm->Next(in);
    EXPECT_EQ(d.command.kind, MoveKind::kStop);
    EXPECT_EQ(d.stage, Stage::kApproach);
    EXPECT_NE(d.reason.find("estimate stale"), std::string::npos);
  }
  const Decision d = sm->Next(in);
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_EQ(d.command.kind, MoveKind::kStop);
  EXPECT_EQ(model_.calls, 0);
}

// A stale or missing bucket state gives STOP; a fresh one afterwards resumes.
TEST_F(StageMachineTest, StaleBucketStops) {
  auto sm = Make();
  ControllerInputs in = Inputs(0.25, 0.0);
  in.bucket_stale = true;
  Decision d = sm->Next(in);
  EXPECT_EQ(d.command.kind, MoveKind::kStop);
  EXPECT_NE(d.reason.find("bucket state stale"), std::string::npos);
  in.bucket_stale = false;
  in.has_bucket = false;
  EXPECT_EQ(sm->Next(in).command.kind, MoveKind::kStop);
  d = sm->Next(Inputs(0.25, 0.0));
  EXPECT_EQ(d.command.kind, MoveKind::kAbsolute);
}

// Within r_S on a predict-only estimate: no scoop (a blind scripted move) and
// no motion; the scoop starts once the rock is measured there, and tracking
// that stays lost fails the episode as usual.
TEST_F(StageMachineTest, NoScoopOnAPredictOnlyEstimate) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  sm->Next(Inputs(0.085, 0.0));  // engaging
  ControllerInputs in = Inputs(0.02, 0.0);
  in.estimate_updated = false;
  Decision d = sm->Next(in);
  EXPECT_EQ(d.stage, Stage::kEngage);
  EXPECT_EQ(d.command.kind, MoveKind::kStop);
  EXPECT_NE(d.reason.find("predict-only"), std::string::npos) << d.reason;
  d = sm->Next(Inputs(0.02, 0.0));
  EXPECT_EQ(d.stage, Stage::kScoop);
  auto lost = Make();
  lost->Next(Inputs(0.25, 0.0));
  lost->Next(Inputs(0.085, 0.0));
  for (int i = 0; i <= config_.max_lost_steps + 1 && d.stage != Stage::kFailed; ++i) d = lost->Next(in);
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_NE(d.command.kind, MoveKind::kRelative);
}

// Tracking lost: engage continues on the coasting estimate, then FAILED ("rock lost").
TEST_F(StageMachineTest, TrackingLostTooLongFails) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  sm->Next(Inputs(0.08, 0.0));
  ControllerInputs in = Inputs(0.2, 0.0);
  in.estimate_updated = false;
  for (int i = 0; i < config_.max_lost_steps; ++i) EXPECT_EQ(sm->Next(in).command.kind, MoveKind::kRelative);
  const Decision d = sm->Next(in);
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_NE(d.reason.find("rock lost"), std::string::npos);
}

TEST_F(StageMachineTest, RockTooFarFails) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  sm->Next(Inputs(0.08, 0.0));
  const Decision d = sm->Next(Inputs(0.4, 0.0));
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_NE(d.reason.find("too far"), std::string::npos);
}

TEST_F(StageMachineTest, StepLimitAndFaultFail) {
  config_.max_steps = 4;
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  sm->Next(Inputs(0.08, 0.0));
  sm->Next(Inputs(0.2, 0.0));
  sm->Next(Inputs(0.2, 0.0));
  Decision d = sm->Next(Inputs(0.2, 0.0));
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_NE(d.reason.find("step limit"), std::string::npos);

  auto sm2 = Make();
  ControllerInputs in = Inputs(0.25, 0.0);
  in.bucket_fault = true;
  d = sm2->Next(in);
  EXPECT_EQ(d.stage, Stage::kFailed);
  EXPECT_EQ(d.reason, "bucket fault");
}

// Approach that never reaches the offset fails after approach.max_steps moves.
TEST_F(StageMachineTest, ApproachNotReachedFails) {
  auto sm = Make();
  for (int i = 0; i < config_.approach.max_steps; ++i) EXPECT_EQ(sm->Next(Inputs(0.25, 0.0)).command.kind, MoveKind::kAbsolute);
  EXPECT_EQ(sm->Next(Inputs(0.25, 0.0)).stage, Stage::kFailed);
}

// Model unreachable during ENGAGE: STOP with the optimizer's reason, no motion.
TEST_F(StageMachineTest, OptimizerFailureStops) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  model_.fail = true;
  const Decision d = sm->Next(Inputs(0.08, 0.0));
  EXPECT_EQ(d.stage, Stage::kEngage);
  EXPECT_EQ(d.command.kind, MoveKind::kStop);
  EXPECT_NE(d.reason.find("injected failure"), std::string::npos);
  model_.fail = false;
  EXPECT_EQ(sm->Next(Inputs(0.08, 0.0)).command.kind, MoveKind::kRelative);
}

// SCOOP does not need the estimate (the rock is inside the bucket, often occluded).
TEST_F(StageMachineTest, ScoopIgnoresStaleEstimate) {
  auto sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  Decision d = sm->Next(Inputs(0.02, 0.0));  // reached? |0.02 - 0.08| > tol -> re-approach
  EXPECT_EQ(d.stage, Stage::kApproach);
  config_.approach.offset_x_m = 0.02;
  sm = Make();
  sm->Next(Inputs(0.25, 0.0));
  d = sm->Next(Inputs(0.02, 0.0));  // reached and already inside r_S: scoop at once
  EXPECT_EQ(d.stage, Stage::kScoop);
  ControllerInputs in = Inputs(0.02, 0.0);
  in.estimate_stale = true;
  d = sm->Next(in);
  EXPECT_EQ(d.stage, Stage::kScoop);
  EXPECT_EQ(d.command.kind, MoveKind::kRelative);
}

// ENGAGE may leave the bucket tilted (u_b includes dtheta_b). The first scoop
// move turns it back to the approach angle on top of its own curl, so the
// scoop ends at the same absolute attitude; later moves are unchanged. With
// the correction off, the scripted moves go out as written.
TEST_F(StageMachineTest, ScoopStartsFromTheApproachAttitude) {
  config_.approach.offset_x_m = 0.02;
  for (const bool correct : {true, false}) {
    config_.scoop_from_approach_attitude = correct;
    auto sm = Make();
    sm->Next(Inputs(0.25, 0.0));
    ControllerInputs in = Inputs(0.02, 0.0);
    in.bucket.theta_rad = -0.22;  // tilted by ENGAGE
    Decision d = sm->Next(in);
    ASSERT_EQ(d.stage, Stage::kScoop);
    EXPECT_NEAR(d.command.dtheta_rad, config_.scoop_moves[0].dtheta_rad + (correct ? 0.22 : 0.0), 1e-12);
    EXPECT_NEAR(d.command.dx_m, config_.scoop_moves[0].dx_m, 0.0);
    in.bucket.theta_rad = -0.22 + d.command.dtheta_rad;
    d = sm->Next(in);
    ASSERT_EQ(d.stage, Stage::kScoop);
    EXPECT_NEAR(d.command.dtheta_rad, config_.scoop_moves[1].dtheta_rad, 0.0);
  }
}

// With scoop_align_z_gain g the first scoop move also moves the bucket by
// g * z_rb of the capture-time estimate (clamped), so the curl starts at the
// rock's height; the other moves and the default (g = 0) are unchanged.
TEST_F(StageMachineTest, ScoopAlignsTheCapturePointWithTheRockHeight) {
  config_.approach.offset_x_m = 0.02;
  config_.approach.tolerance_m = 0.1;
  config_.scoop_align_z_max_m = 0.05;
  struct Case {
    double gain, z_rb, expected_extra_dz;
  };
  for (const Case c : {Case{0.0, 0.03, 0.0}, Case{1.0, 0.03, 0.03}, Case{0.5, -0.04, -0.02}, Case{1.0, 0.09, 0.05},
                       Case{1.0, -0.09, -0.05}}) {
    config_.scoop_align_z_gain = c.gain;
    ModelEngageConfig engage;
    engage.capture_radius_m = 0.12;  // every case is inside r_S at once
    auto sm = MakeModelController(optimizer_, config_, engage);
    sm->Next(Inputs(0.25, 0.0));
    Decision d = sm->Next(Inputs(0.02, c.z_rb));  // reached, inside r_S: the scoop's first move
    ASSERT_EQ(d.stage, Stage::kScoop) << d.reason;
    EXPECT_NEAR(d.command.dz_m, config_.scoop_moves[0].dz_m + c.expected_extra_dz, 1e-12) << c.gain << " " << c.z_rb;
    EXPECT_NEAR(d.command.dx_m, config_.scoop_moves[0].dx_m, 0.0);
    d = sm->Next(Inputs(0.02, c.z_rb));
    ASSERT_EQ(d.stage, Stage::kScoop);
    EXPECT_NEAR(d.command.dz_m, config_.scoop_moves[1].dz_m, 0.0);
  }
  config_.scoop_align_z_gain = -1.0;
  EXPECT_THROW(Make(), std::invalid_argument);
}

// With scoop_lift_above_m t, a capture-time z_rb above t puts one straight
// lift by z_rb - scoop_lift_to_m (at most scoop_align_z_max_m) before the
// scoop's moves, which then follow unchanged (the first one's attitude
// correction from the bucket state after the lift); z_rb at or below t, or
// the default (infinite t), gets the scoop as before, step for step.
TEST_F(StageMachineTest, ScoopLiftsToTheRockOnlyWhenItIsHigh) {
  config_.approach.offset_x_m = 0.02;
  config_.approach.tolerance_m = 0.1;
  config_.scoop_align_z_max_m = 0.05;
  struct Case {
    double above, z_rb, expected_lift;
  };
  for (const Case c : {Case{std::numeric_limits<double>::infinity(), 0.07, 0.0}, Case{0.04, 0.03, 0.0},
                       Case{0.04, 0.04, 0.0}, Case{0.04, 0.065, 0.045}, Case{0.04, 0.09, 0.05}}) {
    config_.scoop_lift_above_m = c.above;
    config_.scoop_lift_to_m = 0.02;
    config_.scoop_lift_duration_s = 1.5;
    ModelEngageConfig engage;
    engage.capture_radius_m = 0.12;  // every case is inside r_S at once
    auto sm = MakeModelController(optimizer_, config_, engage);
    sm->Next(Inputs(0.02, 0.0));
    ControllerInputs in = Inputs(0.02, c.z_rb);
    in.bucket.theta_rad = -0.3;
    Decision d = sm->Next(in);  // reached, inside r_S: the scoop begins
    ASSERT_EQ(d.stage, Stage::kScoop) << d.reason;
    if (c.expected_lift > 0.0) {
      EXPECT_EQ(d.command.kind, MoveKind::kRelative);
      EXPECT_NEAR(d.command.dz_m, c.expected_lift, 1e-12) << c.above << " " << c.z_rb;
      EXPECT_EQ(d.command.dx_m, 0.0);
      EXPECT_EQ(d.command.dtheta_rad, 0.0);
      EXPECT_EQ(d.command.duration_s, 1.5);
      EXPECT_EQ(d.reason, "scoop: lift to the rock's height");
      in.bucket.theta_rad = -0.25;  // the lift left the bucket at another angle
      d = sm->Next(in);
      ASSERT_EQ(d.stage, Stage::kScoop);
    }
    // The scoop as written, its first move turning the bucket back from the
    // angle it has now.
    const double theta_now = in.bucket.theta_rad;
    EXPECT_NEAR(d.command.dtheta_rad, config_.scoop_moves[0].dtheta_rad + config_.approach.theta_b_rad - theta_now,
                1e-12);
    EXPECT_EQ(d.command.dz_m, config_.scoop_moves[0].dz_m);
    for (size_t i = 1; i < config_.scoop_moves.size(); ++i) {
      d = sm->Next(in);
      ASSERT_EQ(d.stage, Stage::kScoop);
      EXPECT_EQ(d.command.dz_m, config_.scoop_moves[i].dz_m);
    }
    EXPECT_EQ(sm->Next(in).stage, Stage::kDone);
  }
  config_.scoop_lift_above_m = std::nan("");
  EXPECT_THROW(Make(), std::invalid_argument);
  config_.scoop_lift_above_m = 0.04;
  config_.scoop_lift_advance_m = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Make(), std::invalid_argument);
  config_.scoop_lift_advance_m = 0.2;
  EXPECT_THROW(Make(), std::invalid_argument);
  config_.scoop_lift_advance_m = std::nan("");
  config_.scoop_lift_above_m = 0.01;
  config_.scoop_lift_to_m = 0.02;  // a target above the threshold
  EXPECT_THROW(Make(), std::invalid_argument);
  config_.scoop_lift_to_m = 0.0;
  config_.scoop_lift_duration_s = 0.0;
  EXPECT_THROW(Make(), std::invalid_argument);
}

// scoop_lift_advance_m replaces the first scoop move's advance after a lift,
// and only then: a scoop without a lift is the scoop as written.
TEST_F(StageMachineTest, ScoopLiftAdvanceChangesOnlyTheFirstMoveAfterALift) {
  config_.approach.offset_x_m = 0.02;
  config_.approach.tolerance_m = 0.1;
  config_.scoop_lift_above_m = 0.04;
  config_.scoop_lift_advance_m = 0.0;
  ModelEngageConfig engage;
  engage.capture_radius_m = 0.12;
  for (const double z_rb : {0.07, 0.02}) {
    auto sm = MakeModelController(optimizer_, config_, engage);
    sm->Next(Inputs(0.02, 0.0));
    const ControllerInputs in = Inputs(0.02, z_rb);
    Decision d = sm->Next(in);
    ASSERT_EQ(d.stage, Stage::kScoop) << d.reason;
    const bool lifted = z_rb > config_.scoop_lift_above_m;
    if (lifted) {
      EXPECT_EQ(d.reason, "scoop: lift to the rock's height");
      d = sm->Next(in);
    }
    EXPECT_EQ(d.command.dx_m, lifted ? 0.0 : config_.scoop_moves[0].dx_m) << z_rb;
    EXPECT_EQ(d.command.dz_m, config_.scoop_moves[0].dz_m);
    for (size_t i = 1; i < config_.scoop_moves.size(); ++i) {
      d = sm->Next(in);
      EXPECT_EQ(d.command.dx_m, config_.scoop_moves[i].dx_m) << "move " << i;
    }
    EXPECT_EQ(sm->Next(in).stage, Stage::kDone);
  }
}

// A bucket state with a NaN pose is never acted on.
TEST_F(StageMachineTest, NonFiniteBucketStateStops) {
  auto sm = Make();
  ControllerInputs in = Inputs(0.25, 0.0);
  in.bucket.theta_rad = std::nan("");
  Decision d = sm->Next(in);
  EXPECT_EQ(d.command.kind, MoveKind::kStop);
  EXPECT_EQ(d.reason, "bucket state not finite");
}

TEST(StageMachineConfigTest, InvalidConfigThrows) {
  testing::StillRockPredictor model;
  CaptureOptimizer opt(model, {});
  StageMachineConfig cfg;
  cfg.scoop_moves.clear();
  EXPECT_THROW(MakeModelController(opt, cfg), std::invalid_argument);
  cfg = {};
  cfg.approach.tolerance_m = 0.0;
  EXPECT_THROW(MakeModelController(opt, cfg), std::invalid_argument);
  EXPECT_THROW(MakeModelController(opt, {}, ModelEngageConfig{0.5, 0.3, 1.0, {}}), std::invalid_argument);
  EXPECT_THROW(StageMachine({}, nullptr), std::invalid_argument);
  EXPECT_STREQ(ToString(Stage::kEngage), "ENGAGE");
}

// With a z-weighted capture metric the capture test measures what J
// minimises: a rock 0.10 m ahead and 0.07 m above the capture point is within
// r_S = 0.13 m (r_R 0.122 m) but not in the metric with w = 4 (0.172 m).
TEST(ModelEngagePolicyTest, TheCaptureTestUsesTheOptimizersMetric) {
  testing::StillRockPredictor model(1e-8);
  ControllerInputs in = Inputs(0.10, 0.07);
  ModelEngageConfig engage;
  engage.capture_radius_m = 0.13;
  CaptureOptimizer euclidean(model, {});
  EXPECT_EQ(ModelEngagePolicy(euclidean, engage).Step(in, 0).kind, EngageOutcome::Kind::kCaptured);
  OptimizerConfig weighted;
  weighted.metric.z_weight = 4.0;
  CaptureOptimizer opt(model, weighted);
  ModelEngagePolicy policy(opt, engage);
  const EngageOutcome out = policy.Step(in, 0);
  ASSERT_EQ(out.kind, EngageOutcome::Kind::kMove);
  EXPECT_GT(out.move.dz_m, 0.0);  // up toward the rock: the height error costs four times as much
  EXPECT_EQ(policy.Step(Inputs(0.10, 0.02), 0).kind, EngageOutcome::Kind::kCaptured);  // 0.108 m
}

}  // namespace
}  // namespace rockex::control
