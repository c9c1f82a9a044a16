// Tests for the scripted baseline (Fig. 1 heuristic): approach, fixed push, scoop, no model.
#include "control/scripted_baseline.h"

#include <gtest/gtest.h>

namespace rockex::control {
namespace {

ControllerInputs Inputs(double x_rb) {
  ControllerInputs in;
  in.has_estimate = true;
  in.estimate = ukf::RockState(x_rb, 0.0, 0.0, 0.0, 0.15);
  in.has_bucket = true;
  in.bucket = {0.5, 0.1, 0.0};
  return in;
}

// 0.10 m push in 0.02 m steps = 5 horizontal moves, then the scoop, then DONE.
TEST(ScriptedBaseline, ApproachPushScoop) {
  StageMachineConfig cfg;
  auto sm = MakeScriptedBaseline(cfg, {0.10, 0.02, 1.0});
  EXPECT_EQ(sm->Next(Inputs(0.3)).command.kind, MoveKind::kAbsolute);
  ControllerInputs in = Inputs(0.08);
  double pushed = 0.0;
  for (int i = 0; i < 5; ++i) {
    const Decision d = sm->Next(in);
    ASSERT_EQ(d.stage, Stage::kEngage);
    ASSERT_EQ(d.command.kind, MoveKind::kRelative);
    EXPECT_EQ(d.command.dz_m, 0.0);
    EXPECT_EQ(d.command.dtheta_rad, 0.0);
    EXPECT_FALSE(d.optimization.has_value());
    pushed += d.command.dx_m;
    in.estimate_stale = true;  // the push needs no estimate
  }
  EXPECT_NEAR(pushed, 0.10, 1e-12);
  for (size_t i = 0; i < cfg.scoop_moves.size(); ++i) EXPECT_EQ(sm->Next(in).stage, Stage::kScoop);
  EXPECT_EQ(sm->Next(in).stage, Stage::kDone);
}

// A push distance that is not a multiple of the step ends with a short step.
TEST(ScriptedBaseline, LastStepIsShort) {
  auto sm = MakeScriptedBaseline({}, {0.05, 0.02, 1.0});
  sm->Next(Inputs(0.3));
  EXPECT_NEAR(sm->Next(Inputs(0.08)).command.dx_m, 0.02, 1e-15);
  EXPECT_NEAR(sm->Next(Inputs(0.08)).command.dx_m, 0.02, 1e-15);
  EXPECT_NEAR(sm->Next(Inputs(0.08)).command.dx_m, 0.01, 1e-12);
  EXPECT_EQ(sm->Next(Inputs(0.08)).stage, Stage::kScoop);
}

TEST(ScriptedBaseline, StaleBucketStillStops) {
  auto sm = MakeScriptedBaseline({}, {});
  sm->Next(Inputs(0.3));
  ControllerInputs in = Inputs(0.08);
  in.bucket_stale = true;
  EXPECT_EQ(sm->Next(in).command.kind, MoveKind::kStop);
  EXPECT_THROW(MakeScriptedBaseline({}, {0.1, 0.0, 1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::control
