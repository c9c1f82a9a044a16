// ArmDriverCore: completion with the end-of-step pose, lock-step, refusals
// with reasons, duplicate ids, watchdog stop on stale/faulty feedback ending
// in HOLDING, CLEAR_FAULT, and nothing moving at rest.
#include "services/arm_driver/arm_driver_core.h"

#include <gtest/gtest.h>

#include <cmath>

#include "services/arm_driver/loopback_backend.h"

namespace rockex::arm_driver {
namespace {

constexpr double kDt = 0.008;

DriverConfig Config() {
  DriverConfig c;
  c.limits = ArmLimits{0.25, 0.5, 1.0, 2.0};
  c.workspace = Workspace{-1.0, 2.0, -0.5, 1.0, -1.5, 1.5};
  c.servo_dt_s = kDt;
  c.feedback_stale_periods = 5;
  return c;
}

// A core wired to a loopback backend, pumped the way main.cc does (without time).
struct Rig {
  explicit Rig(const ArmPose& start = {0.5, 0.2, 0.1}) : core(Config()), arm(start) { Pump(); }
  // Runs the lock-step loop until nothing is left to do; returns setpoints sent.
  std::vector<ArmSetpoint> Pump(int max_steps = 100000) {
    std::vector<ArmSetpoint> sent;
    for (int i = 0; i < max_steps; ++i) {
      if (core.WantsSetpoint()) {
        sent.push_back(core.NextSetpoint());
        arm.Send(sent.back());
      }
      auto fb = arm.Receive(std::chrono::nanoseconds(0));
      if (fb.empty() && core.awaiting_feedback() && !core.open_loop()) core.OnMissedPeriod();
      for (const auto& f : fb) core.OnFeedback(f);
      for (auto& s : core.TakeStates()) states.push_back(s);
      if (!core.busy() && fb.empty()) break;
    }
    return sent;
  }
  Command Cmd(uint64_t id, rig::CommandKind kind, double a = 0, double b = 0, double c = 0, double duration_s = 1.0) {
    return Command{id, 1, kind, a, b, c, duration_s, core.state().stamp_ns, "test"};
  }
  ArmDriverCore core;
  LoopbackBackend arm;
  std::vector<DriverState> states;
};

TEST(ArmDriverCore, FirstFeedbackMakesItReadyAtTheReportedPose) {
  Rig rig({0.5, 0.2, 0.1});
  EXPECT_TRUE(rig.core.ready());
  ASSERT_EQ(rig.states.size(), 1u);
  EXPECT_EQ(rig.states[0].mode, rig::BucketMode::kIdle);
  EXPECT_EQ(rig.states[0].pose.x_m, 0.5);
  EXPECT_EQ(rig.core.held_pose().theta_rad, 0.1);
}

TEST(ArmDriverCore, RelativeCommandCompletesWithEndOfStepPoseAndStamp) {
  Rig rig;
  ASSERT_EQ(rig.core.Submit(rig.Cmd(7, rig::CommandKind::kRelative, 0.02, -0.01, 0.05)).outcome, SubmitOutcome::kAccepted);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kMoving);
  EXPECT_EQ(rig.core.state().active_command_id, 7u);
  const auto sent = rig.Pump();
  ASSERT_EQ(sent.size(), 125u);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(sent[k].seq, k + 1);  // lock-step, one per feedback
    EXPECT_EQ(sent[k].last, k + 1 == sent.size()) << "only the move's last setpoint is marked last";
  }
  const DriverState& done = rig.states.back();
  EXPECT_EQ(done.mode, rig::BucketMode::kIdle);
  EXPECT_EQ(done.last_completed_command_id, 7u);
  EXPECT_EQ(done.active_command_id, 0u);
  EXPECT_NEAR(done.pose.x_m, 0.52, 1e-9);
  EXPECT_NEAR(done.pose.z_m, 0.19, 1e-9);
  EXPECT_NEAR(done.pose.theta_rad, 0.15, 1e-9);
  EXPECT_EQ(done.stamp_ns, 1'000'000'000);  // 125 steps of 8 ms on the rig clock: the end of the step
  EXPECT_EQ(done.velocity.vx_mps, 0.0);
  // Progress while moving: first snapshot is the mode change, then every 10 steps (12 of them), then completion.
  int moving = 0;
  for (const auto& s : rig.states) moving += s.mode == rig::BucketMode::kMoving;
  EXPECT_EQ(moving, 1 + 12);
  // Nothing moves at rest: no setpoint without a command.
  EXPECT_FALSE(rig.core.WantsSetpoint());
  EXPECT_TRUE(rig.Pump().empty());
}

TEST(ArmDriverCore, ConsecutiveSetpointsNeverJumpAcrossCommands) {
  Rig rig;
  std::vector<ArmSetpoint> all;
  ASSERT_EQ(rig.core.Submit(rig.Cmd(1, rig::CommandKind::kRelative, 0.15, 0.0, 0.0, 1.0)).outcome, SubmitOutcome::kAccepted);
  for (auto& s : rig.Pump()) all.push_back(s);
  ASSERT_EQ(rig.core.Submit(rig.Cmd(2, rig::CommandKind::kAbsolute, 0.3, 0.5, -0.2, 2.0)).outcome, SubmitOutcome::kAccepted);
  for (auto& s : rig.Pump()) all.push_back(s);
  ASSERT_EQ(all.size(), 125u + 250u);
  ArmPose prev{0.5, 0.2, 0.1};
  for (const auto& s : all) {
    EXPECT_LE(std::abs(s.pose.x_m - prev.x_m), 0.25 * kDt + 1e-9);
    EXPECT_LE(std::abs(s.pose.z_m - prev.z_m), 0.25 * kDt + 1e-9);
    EXPECT_LE(std::abs(s.pose.theta_rad - prev.theta_rad), 0.5 * kDt + 1e-9);
    prev = s.pose;
  }
  EXPECT_EQ(prev.x_m, 0.3);  // ABSOLUTE lands on the target exactly
  EXPECT_EQ(prev.z_m, 0.5);
  EXPECT_EQ(prev.theta_rad, -0.2);
  EXPECT_EQ(rig.core.state().last_completed_command_id, 2u);
}

TEST(ArmDriverCore, RefusalsCarryReasonsAndIds) {
  Rig rig;
  struct Case {
    Command c;
    const char* needle;
  };
  const int64_t now = rig.core.state().stamp_ns;
  std::vector<Case> cases{
      {rig.Cmd(10, rig::CommandKind::kRelative, 2.0, 0, 0, 5.0), "outside workspace"},
      {rig.Cmd(11, rig::CommandKind::kAbsolute, 0.5, 0.2, 2.0, 5.0), "outside workspace"},
      {rig.Cmd(12, rig::CommandKind::kRelative, 0.3, 0, 0, 1.0), "limit"},
      {rig.Cmd(13, rig::CommandKind::kRelative, 0.24, 0, 0, 1.0), "velocity limit"},
      {rig.Cmd(14, rig::CommandKind::kRelative, NAN, 0, 0, 1.0), "non-finite"},
      {rig.Cmd(15, rig::CommandKind::kRelative, 0.01, 0, 0, INFINITY), "non-finite"},
      {rig.Cmd(16, rig::CommandKind::kRelative, 0.01, 0, 0, 0.0), "duration"},
      {rig.Cmd(17, rig::CommandKind::kRelative, 0.01, 0, 0, 100.0), "exceeds max"},
      {Command{18, 1, rig::CommandKind::kRelative, 0.01, 0, 0, 1.0, now - 2'000'000'000, "t"}, "stale"},
      {Command{19, 1, rig::CommandKind::kRelative, 0.01, 0, 0, 1.0, now + 2'000'000'000, "t"}, "future"},
  };
  for (const auto& k : cases) {
    const SubmitResult r = rig.core.Submit(k.c);
    EXPECT_EQ(r.outcome, SubmitOutcome::kRejected) << k.c.command_id;
    EXPECT_NE(r.reason.find(k.needle), std::string::npos) << k.c.command_id << ": " << r.reason;
    EXPECT_EQ(rig.core.state().last_rejected_command_id, k.c.command_id);
    EXPECT_EQ(rig.core.state().reason, r.reason);
    EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle);
  }
  EXPECT_TRUE(rig.Pump().empty());  // nothing moved
  // A good command still runs afterwards, and clears the reason.
  ASSERT_EQ(rig.core.Submit(rig.Cmd(20, rig::CommandKind::kRelative, 0.01, 0, 0, 1.0)).outcome, SubmitOutcome::kAccepted);
  rig.Pump();
  EXPECT_EQ(rig.core.state().last_completed_command_id, 20u);
  EXPECT_EQ(rig.core.state().last_rejected_command_id, 19u);
  EXPECT_EQ(rig.core.state().reason, "");
}

TEST(ArmDriverCore, DuplicateAndOldIdsAreIgnoredPerWriter) {
  Rig rig;
  ASSERT_EQ(rig.core.Submit(rig.Cmd(5, rig::CommandKind::kRelative, 0.01)).outcome, SubmitOutcome::kAccepted);
  rig.Pump();
  const std::size_t n_states = rig.states.size();
  auto dup = rig.core.Submit(rig.Cmd(5, rig::CommandKind::kRelative, 0.01));
  EXPECT_EQ(dup.outcome, SubmitOutcome::kIgnored);
  EXPECT_NE(dup.reason.find("duplicate"), std::string::npos);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(3, rig::CommandKind::kRelative, 0.01)).outcome, SubmitOutcome::kIgnored);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(0, rig::CommandKind::kStop)).outcome, SubmitOutcome::kIgnored);
  EXPECT_TRUE(rig.Pump().empty());
  EXPECT_EQ(rig.states.size(), n_states);  // no state change at all
  EXPECT_EQ(rig.core.ignored_commands(), 3u);
  // A second writer (a restarted optimizer) has its own sequence.
  Command other = rig.Cmd(1, rig::CommandKind::kRelative, 0.01);
  other.writer = 2;
  EXPECT_EQ(rig.core.Submit(other).outcome, SubmitOutcome::kAccepted);
}

TEST(ArmDriverCore, BusyRefusesOverlappingCommandsButStopPreempts) {
  Rig rig;
  ASSERT_EQ(rig.core.Submit(rig.Cmd(1, rig::CommandKind::kRelative, 0.15, 0, 0, 1.0)).outcome, SubmitOutcome::kAccepted);
  for (int k = 0; k < 40; ++k) {  // run 40 lock-step periods by hand
    rig.arm.Send(rig.core.NextSetpoint());
    for (const auto& f : rig.arm.Receive(std::chrono::nanoseconds(0))) rig.core.OnFeedback(f);
  }
  auto busy = rig.core.Submit(rig.Cmd(2, rig::CommandKind::kRelative, 0.01));
  EXPECT_EQ(busy.outcome, SubmitOutcome::kRejected);
  EXPECT_NE(busy.reason.find("busy"), std::string::npos);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(3, rig::CommandKind::kStop)).outcome, SubmitOutcome::kAccepted);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kStopping);
  const double x_at_stop = rig.core.held_pose().x_m;
  const auto sent = rig.Pump();
  EXPECT_GT(sent.size(), 1u);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle);  // a requested stop is not a fault
  EXPECT_EQ(rig.core.state().last_completed_command_id, 3u);
  EXPECT_LT(rig.core.held_pose().x_m, 0.5 + 0.15);
  EXPECT_GT(rig.core.held_pose().x_m, x_at_stop);
}

// Runs a move until `k` setpoints are acknowledged, then returns the last velocity.
double MoveFor(Rig& rig, int k) {
  EXPECT_EQ(rig.core.Submit(rig.Cmd(1, rig::CommandKind::kRelative, 0.15, -0.1, 0.3, 1.0)).outcome,
            SubmitOutcome::kAccepted);
  double v = 0.0;
  for (int i = 0; i < k; ++i) {
    const ArmSetpoint sp = rig.core.NextSetpoint();
    v = sp.velocity.vx_mps;
    rig.arm.Send(sp);
    for (const auto& f : rig.arm.Receive(std::chrono::nanoseconds(0))) rig.core.OnFeedback(f);
  }
  return v;
}

void ExpectSmoothDeceleration(const std::vector<ArmSetpoint>& sent, double v0) {
  ASSERT_GT(sent.size(), 2u);
  double v_prev = v0;
  for (const auto& s : sent) {
    EXPECT_LE(std::abs(s.velocity.vx_mps - v_prev), 1.0 * kDt + 1e-9);  // within a_max per period
    EXPECT_LE(s.velocity.vx_mps, v_prev + 1e-12);                       // only slowing down
    v_prev = s.velocity.vx_mps;
  }
  EXPECT_LE(std::abs(sent.back().velocity.vx_mps), 1.0 * kDt + 1e-9);
}

TEST(ArmDriverCore, StaleFeedbackStopsSmoothlyOpenLoopAndHolds) {
  Rig rig;
  const double v0 = MoveFor(rig, 50);
  ASSERT_GT(v0, 0.15);
  rig.arm.Mute(true);  // the arm stops answering
  const ArmSetpoint unanswered = rig.core.NextSetpoint();
  rig.arm.Send(unanswered);
  for (int i = 0; i < 5; ++i) rig.core.OnMissedPeriod();
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kMoving);  // 5 periods: not stale yet
  rig.core.OnMissedPeriod();
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kStopping);
  EXPECT_TRUE(rig.core.open_loop());
  EXPECT_NE(rig.core.state().reason.find("stale"), std::string::npos);
  std::vector<ArmSetpoint> sent{unanswered};
  while (rig.core.WantsSetpoint()) sent.push_back(rig.core.NextSetpoint());  // no feedback needed
  ExpectSmoothDeceleration(sent, v0);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kHolding);
  EXPECT_NE(rig.core.state().reason.find("stale"), std::string::npos);
  EXPECT_EQ(rig.core.state().last_completed_command_id, 0u);
  // Holding: motion refused until CLEAR_FAULT; then it moves again.
  rig.arm.Mute(false);
  auto r = rig.core.Submit(rig.Cmd(2, rig::CommandKind::kRelative, 0.01));
  EXPECT_EQ(r.outcome, SubmitOutcome::kRejected);
  EXPECT_NE(r.reason.find("CLEAR_FAULT"), std::string::npos);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(3, rig::CommandKind::kClearFault)).outcome, SubmitOutcome::kAccepted);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle);
  EXPECT_EQ(rig.core.state().reason, "");
  EXPECT_EQ(rig.core.state().last_completed_command_id, 3u);
  // The held pose is re-synced to the last measured one (the arm never saw the stop setpoints).
  EXPECT_EQ(rig.core.held_pose().x_m, rig.core.state().pose.x_m);
  ASSERT_EQ(rig.core.Submit(rig.Cmd(4, rig::CommandKind::kRelative, 0.01)).outcome, SubmitOutcome::kAccepted);
  rig.Pump();
  EXPECT_EQ(rig.core.state().last_completed_command_id, 4u);
}

TEST(ArmDriverCore, BackendFaultStopsSmoothlyLockStepAndHolds) {
  Rig rig;
  const double v0 = MoveFor(rig, 60);
  rig.arm.InjectFault("joint 3 overcurrent");
  const auto sent = rig.Pump();
  ExpectSmoothDeceleration(sent, v0);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kHolding);
  EXPECT_EQ(rig.core.state().reason, "backend fault: joint 3 overcurrent");
  bool saw_stopping = false;
  for (const auto& s : rig.states) saw_stopping |= s.mode == rig::BucketMode::kStopping;
  EXPECT_TRUE(saw_stopping);
}

TEST(ArmDriverCore, TrackingErrorAndPoseResetWhileMovingAreFaults) {
  Rig rig;
  MoveFor(rig, 10);
  const ArmSetpoint sp = rig.core.NextSetpoint();
  ArmFeedback off{sp.seq, 0, sp.pose, false, {}};
  off.pose.z_m += 0.06;
  rig.core.OnFeedback(off);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kStopping);
  EXPECT_NE(rig.core.state().reason.find("tracking error"), std::string::npos);

  Rig rig2;
  MoveFor(rig2, 10);
  rig2.core.OnFeedback(ArmFeedback{0, 0, {0, 0, 0}, false, {}});
  EXPECT_EQ(rig2.core.state().mode, rig::BucketMode::kStopping);
  EXPECT_NE(rig2.core.state().reason.find("pose reset"), std::string::npos);
}

TEST(ArmDriverCore, PoseReportWhileIdleMovesTheHeldPose) {
  Rig rig;
  rig.core.OnFeedback(ArmFeedback{0, 42, {1.0, 0.3, 0.0}, false, {}});  // rig_sim reset the scene
  EXPECT_EQ(rig.core.held_pose().x_m, 1.0);
  EXPECT_EQ(rig.core.state().stamp_ns, 42);
  const auto s = rig.core.TakeStates();
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().pose.x_m, 1.0);
}

TEST(ArmDriverCore, AFaultReportedAtRestHoldsUntilCleared) {
  Rig rig;
  rig.core.OnFeedback(ArmFeedback{0, 50, {0.5, 0.2, 0.1}, true, "safety status PROTECTIVE_STOP"});  // a real arm's e-stop
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kHolding);
  EXPECT_EQ(rig.core.state().reason, "backend fault: safety status PROTECTIVE_STOP");
  EXPECT_EQ(rig.core.Submit(rig.Cmd(1, rig::CommandKind::kRelative, 0.01)).outcome, SubmitOutcome::kRejected);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(2, rig::CommandKind::kClearFault)).outcome, SubmitOutcome::kAccepted);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle);
  EXPECT_EQ(rig.core.Submit(rig.Cmd(3, rig::CommandKind::kRelative, 0.01)).outcome, SubmitOutcome::kAccepted);
}

TEST(ArmDriverCore, NotReadyBeforeFeedbackAndStaleStopAtRestIsHarmless) {
  ArmDriverCore core(Config());
  EXPECT_FALSE(core.ready());
  auto r = core.Submit(Command{1, 1, rig::CommandKind::kRelative, 0.01, 0, 0, 1.0, 0, "t"});
  EXPECT_EQ(r.outcome, SubmitOutcome::kRejected);
  EXPECT_NE(r.reason.find("no arm pose"), std::string::npos);
  EXPECT_EQ(core.Submit(Command{2, 1, rig::CommandKind::kStop, 0, 0, 0, 0, -1'000'000'000'000, "t"}).outcome,
            SubmitOutcome::kAccepted);  // STOP is honoured however old: it only slows down
  EXPECT_EQ(core.state().last_completed_command_id, 2u);
  core.OnMissedPeriod();  // nothing outstanding: nothing happens
  EXPECT_EQ(core.state().mode, rig::BucketMode::kIdle);
}

TEST(ArmDriverCore, BadConfigThrows) {
  DriverConfig c = Config();
  c.workspace.x_min_m = 5.0;
  EXPECT_THROW(ArmDriverCore{c}, std::invalid_argument);
  c = Config();
  c.feedback_stale_periods = 0;
  EXPECT_THROW(ArmDriverCore{c}, std::invalid_argument);
  c = Config();
  c.max_command_age_s = -1;
  EXPECT_THROW(ArmDriverCore{c}, std::invalid_argument);
}

}  // namespace
}  // namespace rockex::arm_driver
