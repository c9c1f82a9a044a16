// The estimator's event logic with an analytic model: one estimate per
// completed step, the step-end pose (also from a delayed mocap stream), lost
// tracking, stale on model failure, re-initialisation per episode.
#include "estimator/estimator_core.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "unit/estimator/still_rock.h"

namespace rockex::estimator {
namespace {

rig::EpisodeEvent Begin(uint32_t episode, int64_t stamp_ns) {
  return {episode, rig::EpisodeEventKind::kBegin, stamp_ns, "", "", 0.0, 0, ""};
}
rig::EpisodeEvent End(uint32_t episode) { return {episode, rig::EpisodeEventKind::kEnd, 0, "", "", 0.0, 0, ""}; }

constexpr int64_t kMs = 1'000'000;

using testing::StillRock;

class EstimatorCoreTest : public ::testing::Test {
 protected:
  EstimatorCoreTest() : core_(model_, Config(), [] { return ModelIdentity{"fake", 7}; }) {}

  static EstimatorConfig Config() {
    EstimatorConfig c = testing::StillRockConfig();
    c.pose_tolerance_s = 0.005;
    c.pose_wait_s = 0.5;
    return c;
  }

  rig::BucketState Bucket(int64_t t_ns, uint64_t completed) const {
    rig::BucketState b;
    b.stamp_ns = t_ns;
    b.x_m = bx_;
    b.z_m = bz_;
    b.theta_rad = bt_;
    b.last_completed_command_id = completed;
    return b;
  }
  void Pose(int64_t t_ns, bool valid = true) {
    rig::RockPose p;
    p.stamp_ns = t_ns;
    p.x_m = rx_;
    p.z_m = rz_;
    p.theta_rad = rt_;
    p.tracking_valid = valid;
    core_.OnRockPose(p, now_);
  }
  rig::BucketCommand Command(rig::CommandKind kind, double a, double b, double c) {
    rig::BucketCommand k;
    k.command_id = next_id_++;
    k.kind = kind;
    k.dx_m = a;
    k.dz_m = b;
    k.dtheta_rad = c;
    k.duration_s = 1.0;
    return k;
  }
  // Issues a command, moves the bucket as it says and reports the completion at t_ns.
  uint64_t Step(rig::CommandKind kind, double a, double b, double c, int64_t t_ns) {
    const rig::BucketCommand k = Command(kind, a, b, c);
    core_.OnCommand(k, now_);
    if (kind == rig::CommandKind::kRelative) {
      bx_ += a, bz_ += b, bt_ += c;
    } else if (kind == rig::CommandKind::kAbsolute) {
      bx_ = a, bz_ = b, bt_ = c;
    }
    core_.OnBucketState(Bucket(t_ns, k.command_id), now_);
    return k.command_id;
  }
  // First bucket state, a STOP step at 1 s and the pose: the initial estimate.
  rig::RockEstimate Initialise() {
    core_.OnBucketState(Bucket(0, 0), now_);
    Step(rig::CommandKind::kStop, 0, 0, 0, 1000 * kMs);
    Pose(1000 * kMs);
    auto e = core_.TakeEstimates();
    EXPECT_EQ(e.size(), 1u);
    return e.empty() ? rig::RockEstimate{} : e[0];
  }

  StillRock model_;
  EstimatorCore core_;
  int64_t now_ = 0;
  uint64_t next_id_ = 1;
  double bx_ = 0.3, bz_ = 0.0, bt_ = 0.0;    // bucket capture point
  double rx_ = 0.5, rz_ = 0.01, rt_ = 0.1;   // rock
};

TEST_F(EstimatorCoreTest, FirstStepInitialisesFromTheMeasurementWithThePriorLength) {
  const rig::RockEstimate e = Initialise();
  EXPECT_EQ(e.step, 0u);
  EXPECT_EQ(e.command_id, 1u);
  EXPECT_TRUE(e.updated);
  EXPECT_FALSE(e.stale);
  EXPECT_NEAR(e.mean(0), 0.2, 1e-12);
  EXPECT_NEAR(e.mean(1), 0.01, 1e-12);
  EXPECT_NEAR(e.mean(2), 0.1, 1e-12);
  EXPECT_NEAR(e.mean(3), 0.0, 1e-12);
  EXPECT_NEAR(e.mean(4), 0.15, 1e-12);
  EXPECT_NEAR(e.covariance(4, 4), 2.5e-3, 1e-15);
  EXPECT_EQ(e.model_server_id, "fake");
  EXPECT_EQ(e.model_version, 7u);
  EXPECT_EQ(model_.calls, 0);  // initialisation does not predict
}

TEST_F(EstimatorCoreTest, WaitsForTheDelayedStepEndPoseAndIgnoresOlderFrames) {
  Initialise();
  const double rock_before = rx_;
  Pose(1990 * kMs);  // the frame just before the step end, with the rock where it was
  rx_ = rock_before + 0.01;  // the rock moved during the step (the model says it stays)
  const uint64_t k = Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  now_ += 100 * kMs;
  core_.Poll(now_);
  EXPECT_TRUE(core_.step_pending());
  EXPECT_TRUE(core_.TakeEstimates().empty()) << "must wait for the frame stamped at the step end";
  Pose(2000 * kMs);  // the delayed mocap frame arrives
  const auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  const rig::RockEstimate& e = es[0];
  EXPECT_EQ(e.command_id, k);
  EXPECT_EQ(e.step, 1u);
  EXPECT_EQ(e.stamp_ns, 2000 * kMs);
  EXPECT_TRUE(e.updated);
  // Predicted x_rb = 0.2 - 0.02 = 0.18; measured 0.51 - 0.32 = 0.19.
  EXPECT_NEAR(e.innovation(0), 0.01, 1e-9);
  EXPECT_NEAR(e.innovation(1), 0.0, 1e-9);
  EXPECT_GT(e.mean(0), 0.18);
  EXPECT_LT(e.mean(0), 0.19 + 1e-9);
  EXPECT_EQ(model_.calls, 1);  // all sigma points in one batch
}

TEST_F(EstimatorCoreTest, AStepTheModelCannotExplainIsGatedAndKeepsTheLength) {
  Initialise();
  rx_ += 0.10;  // the rock jumps 10 cm while the model says it stays
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs);
  const auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  const rig::RockEstimate& e = es[0];
  EXPECT_NE(e.reason.find("innovation gated"), std::string::npos) << e.reason;
  EXPECT_GT(e.nis, core_.config().nis_gate);
  EXPECT_NEAR(e.innovation(0), 0.10, 1e-9);   // predicted 0.18, measured 0.28
  EXPECT_NEAR(e.mean(0), 0.60 - 0.32, 1e-12);  // re-anchored on the measurement
  EXPECT_NEAR(e.mean(4), 0.15, 1e-12);         // lambda_r and its variance as before the step
  EXPECT_NEAR(e.covariance(4, 4), 2.5e-3, 1e-15);
  EXPECT_FALSE(e.stale);
}

TEST_F(EstimatorCoreTest, UsesTheClosestFrameWithinToleranceNotTheFirstAfter) {
  Initialise();
  Pose(1996 * kMs);   // 4 ms early: the closest
  rx_ += 0.05;
  Pose(2006 * kMs);   // 6 ms late
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  const auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].stamp_ns, 1996 * kMs);
  EXPECT_NEAR(es[0].innovation(0), 0.0, 1e-9);
}

TEST_F(EstimatorCoreTest, LostTrackingPredictsOnlyAndRecovers) {
  const rig::RockEstimate e0 = Initialise();
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs, false);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].updated);
  EXPECT_FALSE(es[0].stale);
  EXPECT_NE(es[0].reason.find("tracking lost"), std::string::npos) << es[0].reason;
  EXPECT_NEAR(es[0].mean(0), 0.18, 1e-9);  // the prediction
  EXPECT_GT(es[0].covariance(0, 0), e0.covariance(0, 0) + 0.9e-6);  // grew by Q (1e-6)

  // No frame at all: the bounded wait times out and the step predicts only.
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 3000 * kMs);
  now_ += 400 * kMs;
  core_.Poll(now_);
  EXPECT_TRUE(core_.TakeEstimates().empty());
  now_ += 200 * kMs;
  core_.Poll(now_);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].updated);
  EXPECT_NE(es[0].reason.find("no rock pose"), std::string::npos) << es[0].reason;
  const double grown = es[0].covariance(0, 0);

  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 4000 * kMs);
  Pose(4000 * kMs);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].updated);
  EXPECT_NEAR(es[0].mean(0), 0.5 - 0.36, 1e-6);
  EXPECT_LT(es[0].covariance(0, 0), grown);
  EXPECT_EQ(es[0].step, 3u);
}

TEST_F(EstimatorCoreTest, ModelFailureIsPublishedStaleNeverFresh) {
  Initialise();
  model_.fail = true;
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].stale);
  EXPECT_FALSE(es[0].updated);
  EXPECT_NE(es[0].reason.find("prediction failed"), std::string::npos) << es[0].reason;
  EXPECT_NE(es[0].reason.find("unreachable"), std::string::npos) << es[0].reason;
  // Re-anchored on the measurement: the next good step starts from the rock.
  model_.fail = false;
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 3000 * kMs);
  Pose(3000 * kMs);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].stale);
  EXPECT_TRUE(es[0].updated);
  EXPECT_NEAR(es[0].innovation(0), 0.0, 1e-9);
  EXPECT_NEAR(es[0].mean(0), 0.5 - 0.34, 1e-9);
}

TEST_F(EstimatorCoreTest, AbsoluteAndStopStepsUseTheMeasuredBucketMotion) {
  Initialise();
  // Absolute move by +1 cm in x (within the model's domain): u from the state delta.
  Step(rig::CommandKind::kAbsolute, 0.31, 0.0, 0.02, 2000 * kMs);
  Pose(2000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].updated);
  EXPECT_NEAR(es[0].innovation(0), 0.0, 1e-9);  // predicted 0.19 = measured
  EXPECT_NEAR(es[0].mean(3), 0.02, 1e-5);       // theta_b from the bucket
  // A large approach move bypasses the GP.
  const int calls = model_.calls;
  Step(rig::CommandKind::kAbsolute, 0.40, 0.0, 0.0, 6000 * kMs);
  Pose(6000 * kMs);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(model_.calls, calls);
  EXPECT_NE(es[0].reason.find("outside the model's domain"), std::string::npos) << es[0].reason;
  EXPECT_NEAR(es[0].mean(0), 0.1, 1e-12);
  EXPECT_NEAR(es[0].mean(4), 0.15, 1e-9);  // lambda_r kept
}

TEST_F(EstimatorCoreTest, ThetaBFollowsTheBucketAngle) {
  Initialise();
  bt_ = 0.0;
  Step(rig::CommandKind::kRelative, 0.0, 0.0, 0.04, 2000 * kMs);
  Pose(2000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_NEAR(es[0].mean(3), 0.04, 1e-6);
  EXPECT_LT(es[0].covariance(3, 3), 1e-6);
}

// The bucket's reported angle (0.03) against the commanded rotation (0.04):
// theta_b is uncorrelated with the rest here (the model ignores it), so the
// fused angle is the scalar Kalman step with P- = init 1e-6 + process 1e-6
// and R = theta_b_variance 1e-6: 0.04 + 2/3 (0.03 - 0.04), variance 2/3e-6.
TEST_F(EstimatorCoreTest, TheBucketAngleIsAKalmanUpdateOfTheFilter) {
  Initialise();
  bt_ = -0.01;  // the arm reports a slightly smaller rotation than commanded: ends at 0.03
  Step(rig::CommandKind::kRelative, 0.0, 0.0, 0.04, 2000 * kMs);
  Pose(2000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].reason, "");
  EXPECT_NEAR(es[0].mean(3), 0.04 + 2.0 / 3.0 * (0.03 - 0.04), 1e-12);
  EXPECT_NEAR(es[0].covariance(3, 3), 2.0e-6 / 3.0, 1e-18);
  EXPECT_NEAR(es[0].covariance(3, 4), 0.0, 1e-18);
}

// Non-finite numbers from the network are ignored and counted, nothing
// crashes: a completion state with a NaN angle resolves nothing, the next
// state (with the same completion) resolves the step and its angle is fused;
// a NaN frame is skipped; a NaN command is unseen (u from the bucket motion).
TEST_F(EstimatorCoreTest, NonFiniteNetworkInputIsIgnoredAndCounted) {
  Initialise();
  const double nan = std::nan("");
  const rig::BucketCommand k = Command(rig::CommandKind::kRelative, 0.01, 0.0, 0.04);
  core_.OnCommand(k, now_);
  bx_ += 0.01;
  bt_ = nan;
  core_.OnBucketState(Bucket(2000 * kMs, k.command_id), now_);
  Pose(2000 * kMs);
  EXPECT_TRUE(core_.TakeEstimates().empty()) << "the NaN state ended no step";
  bt_ = 0.03;  // the arm reports a little less rotation than commanded
  core_.OnBucketState(Bucket(2000 * kMs, k.command_id), now_);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].command_id, k.command_id);
  EXPECT_EQ(es[0].note, rig::EstimateNote::kUpdated) << es[0].reason;
  EXPECT_NEAR(es[0].mean(3), 0.04 + 2.0 / 3.0 * (0.03 - 0.04), 1e-12) << "fused with the finite angle";
  EXPECT_EQ(core_.rejected_samples(), 1u);

  rx_ = nan;
  Pose(2500 * kMs);
  rx_ = 0.5;
  rig::BucketCommand bad = Command(rig::CommandKind::kRelative, nan, 0.0, 0.0);
  core_.OnCommand(bad, now_);
  bx_ += 0.01;
  core_.OnBucketState(Bucket(3000 * kMs, bad.command_id), now_);
  Pose(3000 * kMs);
  core_.Flush();
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].command_seen);
  EXPECT_TRUE(es[0].mean.allFinite());
  EXPECT_EQ(core_.rejected_samples(), 3u);
}

TEST_F(EstimatorCoreTest, NewEpisodeReinitialises) {
  Initialise();
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs);
  ASSERT_EQ(core_.TakeEstimates().size(), 1u);
  core_.OnEpisodeEvent(Begin(2, 2500 * kMs), now_);
  EXPECT_FALSE(core_.initialized());
  EXPECT_EQ(core_.episode(), 2u);
  core_.OnEpisodeEvent(Begin(2, 2500 * kMs), now_);  // a repeat does nothing more
  bx_ = 0.1, rx_ = 0.7, rz_ = 0.0, rt_ = -0.2;  // the rig was reset
  Step(rig::CommandKind::kStop, 0, 0, 0, 3000 * kMs);
  Pose(3000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].step, 0u);
  EXPECT_EQ(es[0].episode, 2u);
  EXPECT_EQ(es[0].reason, "initialised from the measurement");
  EXPECT_NEAR(es[0].mean(0), 0.6, 1e-12);
  EXPECT_NEAR(es[0].mean(2), -0.2, 1e-12);
  EXPECT_NEAR(es[0].mean(4), 0.15, 1e-12);
}

// A campaign's END of episode 3 overtook rig_sim's BEGIN of 3 (two writers):
// the late BEGIN starts nothing (rig/episode_tracker.h). The old rule (any
// BEGIN of another number restarts) threw away the running filter and the
// poses older than the late BEGIN, and numbered the estimates 3.
TEST_F(EstimatorCoreTest, ABeginAfterItsEndDoesNotRestartTheFilter) {
  core_.OnEpisodeEvent(Begin(2, 0), now_);
  Initialise();
  core_.OnEpisodeEvent(End(3), now_);
  core_.OnEpisodeEvent(Begin(3, 1500 * kMs), now_);
  EXPECT_TRUE(core_.initialized());
  EXPECT_EQ(core_.episode(), 2u);
  EXPECT_EQ(core_.episode_counts().late_begins, 1u);
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs);
  const auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].step, 1u);
  EXPECT_EQ(es[0].episode, 2u);
  EXPECT_TRUE(es[0].updated) << es[0].reason;
}

// The reset's mocap frame (stamped at the reset, as the BEGIN is) can reach
// the estimator before the BEGIN: it must survive the re-initialisation, or
// the episode's sync step (a STOP: the idle simulator makes no new frame)
// never finds its pose. Older frames are the last episode's and go.
TEST_F(EstimatorCoreTest, AFrameOfTheNewEpisodeThatCameBeforeItsBeginIsKept) {
  Initialise();
  Pose(2400 * kMs);                 // the old episode's last frame
  bx_ = 0.1, rx_ = 0.7, rt_ = -0.2;  // the rig was reset at 2.5 s
  Pose(2500 * kMs);                 // its first frame, before the BEGIN
  core_.OnEpisodeEvent(Begin(2, 2500 * kMs), now_);
  Step(rig::CommandKind::kStop, 0, 0, 0, 2500 * kMs);  // the sync step ends at once
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].stale) << es[0].reason;
  EXPECT_EQ(es[0].reason, "initialised from the measurement");
  EXPECT_NEAR(es[0].mean(0), 0.6, 1e-12);
  EXPECT_NEAR(es[0].mean(2), -0.2, 1e-12);
}

// The sync step after a reset completed before the arm driver saw the reset:
// the completion state is the old bucket pose, stamped before the BEGIN, and
// the nearest frame is the new rock. No estimate from that pair; the next
// step, ended by a state of the new episode, initialises.
TEST_F(EstimatorCoreTest, ABucketStateOlderThanTheBeginDoesNotInitialise) {
  Initialise();
  bx_ = 0.45, bz_ = 0.25;  // the old episode ended with the bucket lifted
  core_.OnBucketState(Bucket(2499 * kMs, 1), now_);
  rx_ = 0.7, rt_ = -0.2;   // the reset at 2.5 s: a new rock
  Pose(2500 * kMs);
  core_.OnEpisodeEvent(Begin(2, 2500 * kMs), now_);
  Step(rig::CommandKind::kStop, 0, 0, 0, 2499 * kMs);  // completed on the old state's stamp
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].stale);
  EXPECT_NE(es[0].reason.find("predates the episode's BEGIN"), std::string::npos) << es[0].reason;
  EXPECT_FALSE(core_.initialized());
  bx_ = 0.1, bz_ = 0.0;  // the reset pose, now reported
  Step(rig::CommandKind::kStop, 0, 0, 0, 2500 * kMs);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].stale) << es[0].reason;
  EXPECT_EQ(es[0].reason, "initialised from the measurement");
  EXPECT_NEAR(es[0].mean(0), 0.6, 1e-12);
  EXPECT_NEAR(es[0].mean(1), 0.01, 1e-12);
}

TEST_F(EstimatorCoreTest, WithoutAnyPoseTheFirstStepIsStaleNotInitialised) {
  core_.OnBucketState(Bucket(0, 0), now_);
  Step(rig::CommandKind::kStop, 0, 0, 0, 1000 * kMs);
  core_.Flush();
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].stale);
  EXPECT_FALSE(core_.initialized());
}

TEST(EstimatorConfig, RejectsInvalidValues) {
  StillRock m;
  EstimatorConfig c;
  c.initial_length_m = -0.1;
  EXPECT_THROW(EstimatorCore(m, c), std::invalid_argument);
  c = EstimatorConfig{};
  c.theta_b_variance = 0.0;
  EXPECT_THROW(EstimatorCore(m, c), std::invalid_argument);
  c = EstimatorConfig{};
  c.limits.max_dl_m = std::nan("");
  EXPECT_THROW(EstimatorCore(m, c), std::invalid_argument);
  c = testing::StillRockConfig();
  c.limits.min_length_m = 0.3;  // above the model's 0.22 m: nothing left
  EXPECT_THROW(EstimatorCore(m, c), std::invalid_argument);
}

std::array<double, 8> Ranges(double fill, double lambda, double dl) {
  std::array<double, 8> a;
  a.fill(fill);
  a[4] = lambda;
  a[6] = dl;
  return a;
}

// The domain of xi's training ranges is lambda_r's range (xi 4) and dL_b's
// maximum (xi 6); a range that cannot be a filter's is an error, not a domain.
TEST(EstimatorModelDomain, FromTheInputRanges) {
  std::string error;
  auto d = ModelDomainOf(Ranges(-1.0, 0.10, 0.001), Ranges(1.0, 0.18, 0.0276), error);
  ASSERT_TRUE(d) << error;
  EXPECT_EQ(*d, (ModelDomain{0.10, 0.18, 0.0276}));
  EXPECT_FALSE(ModelDomainOf(Ranges(0.0, 0.0, 0.0), Ranges(0.0, 0.0, 0.0), error)) << "an older server's zeros";
  EXPECT_NE(error.find("lambda_r range [0, 0]"), std::string::npos) << error;
  EXPECT_FALSE(ModelDomainOf(Ranges(-1.0, 0.12, 0.0), Ranges(1.0, 0.12, 0.02), error)) << "one rock length";
  EXPECT_NE(error.find("empty"), std::string::npos) << error;
  EXPECT_FALSE(ModelDomainOf(Ranges(-1.0, 0.18, 0.0), Ranges(1.0, 0.10, 0.02), error)) << "inverted";
  EXPECT_FALSE(ModelDomainOf(Ranges(-1.0, 0.10, 0.0), Ranges(1.0, std::nan(""), 0.02), error));
  EXPECT_FALSE(ModelDomainOf(Ranges(-1.0, 0.10, 0.0), Ranges(1.0, 0.18, -0.01), error)) << "dL_b inverted";
  EXPECT_FALSE(ModelDomainOf(Ranges(-1.0, 0.10, -0.02), Ranges(1.0, 0.18, 0.0), error)) << "no step";
  const std::array<double, 5> five{};
  EXPECT_FALSE(ModelDomainOf(five, Ranges(1.0, 0.18, 0.02), error));
  // Other inputs are the optimizer's business (model_client::DomainOf).
  EXPECT_TRUE(ModelDomainOf(Ranges(5.0, 0.10, 0.0), Ranges(-5.0, 0.18, 0.02), error));
}

// Explicit limits narrow the model's domain and never widen it; narrowed to
// nothing is an error. The longest step through the GP is the longest
// trained one + 5 mm, capped (never raised) by --model-max-dl-m.
TEST(EstimatorModelDomain, LimitsNarrowNeverWiden) {
  const ModelDomain model{0.10, 0.18, 0.0276};
  std::string error;
  DomainLimits wide;
  wide.min_length_m = 0.05, wide.max_length_m = 0.22;
  EXPECT_EQ(*Narrowed(model, wide, error), model);
  DomainLimits narrow;
  narrow.min_length_m = 0.12;
  EXPECT_EQ(*Narrowed(model, narrow, error), (ModelDomain{0.12, 0.18, 0.0276}));
  EXPECT_EQ(*Narrowed(model, DomainLimits{}, error), model);
  DomainLimits disjoint;
  disjoint.max_length_m = 0.08;
  EXPECT_FALSE(Narrowed(model, disjoint, error));
  EXPECT_NE(error.find("to nothing"), std::string::npos) << error;

  StillRock m;
  EstimatorConfig c;
  c.model_domain = model;
  EXPECT_NEAR(EstimatorCore(m, c).max_step_through_model_m(), 0.0326, 1e-15);
  c.limits.max_dl_m = 0.025;
  EXPECT_NEAR(EstimatorCore(m, c).max_step_through_model_m(), 0.025, 1e-15);
  c.limits.max_dl_m = 0.05;
  EXPECT_NEAR(EstimatorCore(m, c).max_step_through_model_m(), 0.0326, 1e-15) << "a cap, not a raise";
  EXPECT_EQ(EstimatorCore(m, EstimatorConfig{}).max_step_through_model_m(), 0.0) << "no domain yet";
}

// Before the model's domain is known no estimate initialises (stale, said
// why); once it comes the first step initialises, the prior clamped into it.
TEST(EstimatorModelDomain, NoEstimateBeforeTheDomainThenThePriorClampedIntoIt) {
  StillRock m;
  EstimatorConfig c;
  c.initial_length_m = 0.15;
  EstimatorCore core(m, c);
  EXPECT_FALSE(core.domain());
  rig::BucketState b;
  b.x_m = 0.3;
  core.OnBucketState(b, 0);
  rig::RockPose p;
  p.x_m = 0.5;
  p.stamp_ns = 1000 * kMs;
  rig::BucketCommand k;
  k.command_id = 1;
  k.kind = rig::CommandKind::kStop;
  core.OnCommand(k, 0);
  b.stamp_ns = 1000 * kMs;
  b.last_completed_command_id = 1;
  core.OnBucketState(b, 0);
  core.OnRockPose(p, 0);
  auto es = core.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_TRUE(es[0].stale);
  EXPECT_EQ(es[0].note, rig::EstimateNote::kNotInitialised);
  EXPECT_NE(es[0].reason.find("no model domain"), std::string::npos) << es[0].reason;
  EXPECT_FALSE(core.initialized());

  std::string error;
  ASSERT_TRUE(core.SetModelDomain({0.16, 0.20, 0.025}, error)) << error;
  k.command_id = 2;
  core.OnCommand(k, 0);
  b.stamp_ns = p.stamp_ns = 2000 * kMs;
  b.last_completed_command_id = 2;
  core.OnBucketState(b, 0);
  core.OnRockPose(p, 0);
  es = core.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_FALSE(es[0].stale) << es[0].reason;
  EXPECT_EQ(es[0].note, rig::EstimateNote::kInitialised);
  EXPECT_DOUBLE_EQ(es[0].mean(4), 0.16) << "the 0.15 m prior, clamped into the model's range";
}

// A new domain (hot swap) applies from the next step: lambda_r is projected
// into the new range at once, the new largest dL_b decides which steps go
// through the model; one that the limits narrow to nothing is refused and
// the last one kept.
TEST_F(EstimatorCoreTest, AHotSwappedDomainAppliesFromTheNextStep) {
  Initialise();
  std::string error;
  ASSERT_TRUE(core_.SetModelDomain({0.05, 0.12, 0.01}, error)) << error;  // steps up to 0.015 m through the model
  Step(rig::CommandKind::kRelative, 0.01, 0.0, 0.0, 2000 * kMs);
  Pose(2000 * kMs);
  auto es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].note, rig::EstimateNote::kUpdated) << es[0].reason;
  EXPECT_LE(es[0].mean(4), 0.12) << "lambda_r projected into the new range";
  const int calls = model_.calls;
  // The rock stays; a 0.02 m step is now longer than the model's steps.
  Step(rig::CommandKind::kRelative, 0.02, 0.0, 0.0, 3000 * kMs);
  Pose(3000 * kMs);
  es = core_.TakeEstimates();
  ASSERT_EQ(es.size(), 1u);
  EXPECT_EQ(es[0].note, rig::EstimateNote::kOutsideDomain) << es[0].reason;
  EXPECT_EQ(model_.calls, calls);

  EstimatorConfig c = testing::StillRockConfig();
  c.limits.max_length_m = 0.1;
  EstimatorCore limited(model_, c);
  EXPECT_FALSE(limited.SetModelDomain({0.12, 0.2, 0.02}, error)) << "max 0.1 leaves nothing of [0.12, 0.2]";
  EXPECT_EQ(*limited.domain(), (ModelDomain{0.05, 0.1, 0.02})) << "the last one stays";
}

}  // namespace
}  // namespace rockex::estimator
