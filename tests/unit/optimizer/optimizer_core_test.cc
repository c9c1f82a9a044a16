// The optimizer's event logic over a simulated rig (bucket moves exactly as
// commanded, the rock stays put, the "estimator" reports the true relative
// pose): acts only on the estimate of the command in flight, STOP on stale
// inputs, faults end the episode, decisions come out in order.
#include "optimizer/optimizer_core.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control/model_engage.h"
#include "unit/control/analytic_predictors.h"

namespace rockex::optimizer {
namespace {

rig::EpisodeEvent Begin(uint32_t episode, int64_t stamp_ns) {
  return {episode, rig::EpisodeEventKind::kBegin, stamp_ns, "", "", 0.0, 0, ""};
}
rig::EpisodeEvent End(uint32_t episode, int64_t stamp_ns) {
  return {episode, rig::EpisodeEventKind::kEnd, stamp_ns, "", "", 0.0, 0, ""};
}

using control::Stage;
using rig::CommandKind;
constexpr int64_t kS = 1'000'000'000;

class OptimizerCoreTest : public ::testing::Test {
 protected:
  // horizon: the ENGAGE look-ahead H (control/lookahead.h); 1 is the paper's argmin J.
  explicit OptimizerCoreTest(int horizon = 1)
      : optimizer_(model_, {}),
        core_(control::MakeModelController(optimizer_, control::StageMachineConfig{}, Engage(horizon)),
              OptimizerCoreConfig{}) {}
  static control::ModelEngageConfig Engage(int horizon) {
    control::ModelEngageConfig e;
    e.lookahead.horizon = horizon;
    return e;
  }

  rig::BucketState Bucket(uint64_t completed) const {
    rig::BucketState b;
    b.stamp_ns = rig_ns_;
    b.x_m = bx_;
    b.z_m = bz_;
    b.theta_rad = bt_;
    b.last_completed_command_id = completed;
    return b;
  }
  rig::RockEstimate TrueEstimate(uint64_t command_id) const {
    rig::RockEstimate e;
    e.command_id = command_id;
    e.stamp_ns = rig_ns_;
    e.mean << rx_ - bx_, rz_ - bz_, 0.0, bt_, 0.15;
    e.updated = true;
    return e;
  }
  // The arm executes `c` and reports its completion.
  void Execute(const rig::BucketCommand& c) {
    if (c.kind == rig::CommandKind::kRelative) {
      bx_ += c.dx_m, bz_ += c.dz_m, bt_ += c.dtheta_rad;
    } else if (c.kind == rig::CommandKind::kAbsolute) {
      bx_ = c.dx_m, bz_ = c.dz_m, bt_ = c.dtheta_rad;
    }
    rig_ns_ += static_cast<int64_t>(c.duration_s * 1e9) + 8'000'000;
    now_ += kS / 100;
    core_.OnBucketState(Bucket(c.command_id), now_);
  }
  // Starts an episode: returns the sync STOP.
  rig::BucketCommand Start() {
    core_.StartEpisode(1, now_);
    EXPECT_TRUE(core_.TakeCommands().empty()) << "no command before the bucket pose is known";
    core_.OnBucketState(Bucket(0), now_);
    auto cs = core_.TakeCommands();
    EXPECT_EQ(cs.size(), 1u);
    return cs.empty() ? rig::BucketCommand{} : cs[0];
  }

  control::testing::StillRockPredictor model_;
  control::CaptureOptimizer optimizer_;
  OptimizerCore core_;
  int64_t now_ = 0, rig_ns_ = 5 * kS;
  double bx_ = 0.3, bz_ = 0.0, bt_ = 0.0;
  double rx_ = 0.5, rz_ = 0.0;
};

TEST_F(OptimizerCoreTest, RunsAnEpisodeToDoneWithOneCommandInFlightAndOrderedReports) {
  const auto sync = Start();
  EXPECT_EQ(sync.kind, rig::CommandKind::kStop);
  EXPECT_EQ(sync.command_id, 1u);
  EXPECT_EQ(sync.issued_ns, rig_ns_);
  std::vector<rig::BucketCommand> issued{sync};
  std::vector<ControllerState> reports = core_.TakeReports();
  rig::BucketCommand in_flight = sync;
  for (int i = 0; i < 40 && core_.active(); ++i) {
    Execute(in_flight);
    EXPECT_TRUE(core_.TakeCommands().empty()) << "must wait for the estimate of command " << in_flight.command_id;
    core_.OnEstimate(TrueEstimate(in_flight.command_id), now_);
    auto cs = core_.TakeCommands();
    auto rs = core_.TakeReports();
    ASSERT_EQ(rs.size(), 1u);
    reports.push_back(rs[0]);
    if (cs.empty()) break;
    ASSERT_EQ(cs.size(), 1u);
    EXPECT_EQ(cs[0].command_id, in_flight.command_id + 1);
    EXPECT_EQ(rs[0].command_id, cs[0].command_id);
    EXPECT_EQ(core_.in_flight(), cs[0].command_id);
    EXPECT_EQ(cs[0].issued_ns, rig_ns_);
    in_flight = cs[0];
    issued.push_back(cs[0]);
  }
  EXPECT_FALSE(core_.active());
  EXPECT_EQ(reports.back().stage, Stage::kDone);
  // Stages never go back: IDLE -> APPROACH -> ENGAGE -> SCOOP -> DONE.
  std::vector<Stage> seen;
  for (const auto& r : reports) {
    if (seen.empty() || seen.back() != r.stage) seen.push_back(r.stage);
  }
  EXPECT_EQ(seen, (std::vector<Stage>{Stage::kIdle, Stage::kApproach, Stage::kEngage, Stage::kScoop, Stage::kDone}));
  // The approach is absolute to 8 cm behind the rock; each ENGAGE step is a
  // 2 cm push straight at it (still rock: phi = 0, dL = dL_max).
  EXPECT_EQ(issued[1].kind, rig::CommandKind::kAbsolute);
  EXPECT_NEAR(issued[1].dx_m, 0.42, 1e-12);
  int engage = 0;
  for (const auto& r : reports) {
    if (r.stage != Stage::kEngage) continue;
    ++engage;
    EXPECT_NEAR(r.dl_m, 0.02, 1e-4);
    EXPECT_NEAR(r.phi_rad, 0.0, 1e-2);
    EXPECT_GE(r.round_trips, 1u);
    EXPECT_LE(r.round_trips, 5u);
  }
  EXPECT_EQ(engage, 3);
  for (size_t i = 0; i < issued.size(); ++i) {
    if (issued[i].kind == rig::CommandKind::kRelative && reports[i].stage == Stage::kEngage) {
      EXPECT_NEAR(issued[i].dx_m, 0.02, 1e-4);
      EXPECT_NEAR(issued[i].dz_m, 0.0, 1e-4);
    }
  }
  // Captured 2 cm from the rock (r_S = 3 cm) at x_b = 0.48, then the first scoop move pushes 2 cm on.
  EXPECT_NEAR(bx_, 0.50, 1e-3);
}

class OptimizerCoreLookaheadTest : public OptimizerCoreTest {
 protected:
  OptimizerCoreLookaheadTest() : OptimizerCoreTest(2) {}
};

// --horizon 2 changes only ENGAGE: the still rock is pushed straight at as
// with H = 1 (the look-ahead keeps u*), each decision says what the
// look-ahead chose, and its round trips include the look-ahead's one.
TEST_F(OptimizerCoreLookaheadTest, LooksAheadInEngageOnlyAndSaysSo) {
  rig::BucketCommand in_flight = Start();
  std::vector<ControllerState> reports = core_.TakeReports();
  for (int i = 0; i < 40 && core_.active(); ++i) {
    Execute(in_flight);
    core_.OnEstimate(TrueEstimate(in_flight.command_id), now_);
    auto cs = core_.TakeCommands();
    for (auto& r : core_.TakeReports()) reports.push_back(r);
    if (cs.empty()) break;
    in_flight = cs[0];
  }
  EXPECT_EQ(reports.back().stage, Stage::kDone);
  int engage = 0;
  for (const auto& r : reports) {
    const bool looked = r.reason.find("look-ahead H 2 chose 0 of") != std::string::npos;
    if (r.stage != Stage::kEngage || r.command_id == 0 || r.dl_m == 0.0) {
      EXPECT_FALSE(looked) << r.reason;
      continue;
    }
    ++engage;
    EXPECT_TRUE(looked) << r.reason;
    EXPECT_NEAR(r.dl_m, 0.02, 1e-4);
    EXPECT_NEAR(r.phi_rad, 0.0, 1e-2);
    EXPECT_GE(r.round_trips, 2u);
    EXPECT_LE(r.round_trips, 6u);
  }
  EXPECT_EQ(engage, 3);
  EXPECT_NEAR(bx_, 0.50, 1e-3);
}

TEST_F(OptimizerCoreTest, IgnoresEstimatesOfOtherCommandsAndWaitsForTheCompletion) {
  const auto sync = Start();
  core_.TakeReports();
  core_.OnEstimate(TrueEstimate(sync.command_id), now_);  // before the arm reported completion
  EXPECT_TRUE(core_.TakeCommands().empty());
  Execute(sync);  // now both are in: decide
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  Execute(cs[0]);
  core_.OnEstimate(TrueEstimate(cs[0].command_id + 5), now_);  // not ours
  core_.OnEstimate(TrueEstimate(sync.command_id), now_);       // an old one
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.OnEstimate(TrueEstimate(cs[0].command_id), now_);
  EXPECT_EQ(core_.TakeCommands().size(), 1u);
}

TEST_F(OptimizerCoreTest, StaleEstimatesOnlyEverGiveStopsThenFail) {
  auto c = Start();
  core_.TakeReports();
  for (int i = 0; i < 4; ++i) {
    Execute(c);
    rig::RockEstimate e = TrueEstimate(c.command_id);
    e.stale = true;
    e.reason = "prediction failed: timeout";
    core_.OnEstimate(e, now_);
    auto cs = core_.TakeCommands();
    auto rs = core_.TakeReports();
    ASSERT_EQ(cs.size(), 1u);
    ASSERT_EQ(rs.size(), 1u);
    EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop) << "never a move from a missing prediction";
    EXPECT_NE(rs[0].reason.find("estimate stale"), std::string::npos) << rs[0].reason;
    EXPECT_NE(rs[0].reason.find("prediction failed"), std::string::npos) << rs[0].reason;
    if (i < 3) {
      EXPECT_EQ(rs[0].stage, Stage::kIdle);
      EXPECT_TRUE(core_.active());
    } else {
      EXPECT_EQ(rs[0].stage, Stage::kFailed);  // max_stale_steps = 3
      EXPECT_FALSE(core_.active());
    }
    c = cs[0];
  }
  Execute(c);
  core_.OnEstimate(TrueEstimate(c.command_id), now_);
  EXPECT_TRUE(core_.TakeCommands().empty()) << "nothing after the episode ended";
}

TEST_F(OptimizerCoreTest, AnEstimateOldOnTheRigClockIsStale) {
  const auto sync = Start();
  Execute(sync);
  rig::RockEstimate e = TrueEstimate(sync.command_id);
  e.stamp_ns = rig_ns_ - kS;  // 1 s older than the completion (max 0.5 s)
  core_.OnEstimate(e, now_);
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_NE(core_.TakeReports().back().reason.find("old on the rig clock"), std::string::npos);
}

TEST_F(OptimizerCoreTest, ArmFaultOrRefusalFailsTheEpisodeWithAStop) {
  auto c = Start();
  rig::BucketState b = Bucket(0);
  b.mode = rig::BucketMode::kHolding;
  b.reason = "tracking error";
  core_.OnBucketState(b, now_);
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  auto rs = core_.TakeReports();
  EXPECT_EQ(rs.back().stage, Stage::kFailed);
  EXPECT_NE(rs.back().reason.find("bucket fault"), std::string::npos) << rs.back().reason;
  EXPECT_FALSE(core_.active());

  // A new episode; the arm refuses its sync command.
  core_.OnEpisodeEvent(Begin(2, rig_ns_), now_);
  c = core_.TakeCommands().at(0);
  rig::BucketState r = Bucket(0);
  r.last_rejected_command_id = c.command_id;
  r.reason = "stale: issued 0.9 s ago";
  core_.OnBucketState(r, now_);
  cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  rs = core_.TakeReports();
  EXPECT_EQ(rs.back().stage, Stage::kFailed);
  EXPECT_EQ(rs.back().episode, 2u);
  EXPECT_NE(rs.back().reason.find("refused"), std::string::npos) << rs.back().reason;
}

TEST_F(OptimizerCoreTest, NoEstimateWithinTheStepTimeoutGivesAStop) {
  const auto sync = Start();
  Execute(sync);
  core_.TakeReports();
  core_.Poll(now_ + 14 * kS);
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.Poll(now_ + 16 * kS);
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_NE(core_.TakeReports().back().reason.find("no estimate"), std::string::npos);
}

// A step that takes long on the wall clock to execute (a long approach move
// on a simulator slowed by a busy machine) is not an estimator timeout: the
// step timeout runs from the completion. A silent arm mid-step still stops.
TEST_F(OptimizerCoreTest, TheStepTimeoutRunsFromTheCompletionAndASilentArmStops) {
  const auto sync = Start();
  Execute(sync);
  core_.OnEstimate(TrueEstimate(sync.command_id), now_);
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);  // the first approach move
  const auto move = cs[0];
  core_.TakeReports();
  for (int s = 1; s <= 30; ++s) {  // 30 s executing, a moving state every second
    now_ += kS;
    core_.OnBucketState(Bucket(sync.command_id), now_);
    core_.Poll(now_);
  }
  EXPECT_TRUE(core_.TakeCommands().empty()) << "a STOP while the arm was still executing";
  Execute(move);  // completed now
  core_.Poll(now_ + 14 * kS);
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.Poll(now_ + 16 * kS);
  cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_NE(core_.TakeReports().back().reason.find("of its completion"), std::string::npos);

  // The STOP is in flight, the arm reports once (not its completion) and
  // then says nothing for longer than max_bucket_silence_s (3 s).
  const int64_t t1 = now_ + 16 * kS;
  core_.OnBucketState(Bucket(move.command_id), t1);
  core_.Poll(t1 + 2 * kS);
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.Poll(t1 + 4 * kS);
  cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_EQ(core_.TakeReports().back().note, DecisionNote::kBucketSilent);
}

TEST_F(OptimizerCoreTest, EpisodeEndStopsIssuingAndABeginRestartsWithASync) {
  const auto sync = Start();
  core_.OnEpisodeEvent(End(1, rig_ns_), now_);
  EXPECT_FALSE(core_.active());
  Execute(sync);
  core_.OnEstimate(TrueEstimate(sync.command_id), now_);
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.OnEpisodeEvent(Begin(1, rig_ns_), now_);  // a repeat of the ended episode's BEGIN
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.OnEpisodeEvent(Begin(3, rig_ns_), now_);
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_GT(cs[0].command_id, sync.command_id);
  EXPECT_EQ(core_.episode(), 3u);
}

// The rig's BEGIN and its pose report reach the optimizer and the arm driver
// by different paths: a sync STOP sent on the BEGIN alone could complete
// with the old scene's bucket (stamped before the BEGIN). The sync waits for
// a bucket state of the new scene, whatever the arrival order.
TEST_F(OptimizerCoreTest, TheSyncWaitsForABucketStateOfTheNewScene) {
  core_.OnBucketState(Bucket(0), now_);  // the old scene's bucket
  const int64_t begin_ns = rig_ns_ + 1'000'000;
  core_.OnEpisodeEvent(Begin(4, begin_ns), now_);
  EXPECT_TRUE(core_.TakeCommands().empty()) << "sync sent on a bucket state older than the BEGIN";
  core_.OnBucketState(Bucket(0), now_);  // a heartbeat of the old scene
  EXPECT_TRUE(core_.TakeCommands().empty());
  rig_ns_ = begin_ns;
  core_.OnBucketState(Bucket(0), now_);  // the arm adopted the new pose
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  EXPECT_EQ(cs[0].issued_ns, begin_ns);
}

// A campaign's END of episode k can overtake the rig's BEGIN of k (two
// writers): the late BEGIN must not start k, or the optimizer moves the arm
// while the campaign resets the rig. The next BEGIN starts normally, and an
// episode number may be used again after that.
TEST_F(OptimizerCoreTest, ABeginAfterItsEpisodesEndDoesNotStartIt) {
  core_.OnBucketState(Bucket(0), now_);
  core_.OnEpisodeEvent(End(0, rig_ns_), now_);  // END 0 first
  core_.OnEpisodeEvent(Begin(0, rig_ns_), now_);   // then the late BEGIN 0
  EXPECT_FALSE(core_.active());
  EXPECT_TRUE(core_.TakeCommands().empty());
  core_.OnEpisodeEvent(Begin(1, rig_ns_), now_);
  EXPECT_TRUE(core_.active());
  auto cs = core_.TakeCommands();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_EQ(cs[0].kind, rig::CommandKind::kStop);
  core_.OnEpisodeEvent(End(1, rig_ns_), now_);
  core_.OnEpisodeEvent(Begin(0, rig_ns_), now_);  // a later campaign's episode 0
  EXPECT_TRUE(core_.active());
  EXPECT_EQ(core_.episode(), 0u);
}

TEST(OptimizerCore, RejectsBadConfig) {
  control::testing::StillRockPredictor m;
  control::CaptureOptimizer opt(m, {});
  OptimizerCoreConfig c;
  c.max_estimate_age_s = 0;
  EXPECT_THROW(OptimizerCore(control::MakeModelController(opt, {}), c), std::invalid_argument);
  EXPECT_THROW(OptimizerCore(nullptr, OptimizerCoreConfig{}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::optimizer
