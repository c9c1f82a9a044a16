// Tests for the receding-horizon controller (lookahead.h): H = 1 is the
// one-step optimizer bit for bit, the Predict calls stay within the bound,
// a first move that leads into a costly state is passed over, bad input is
// an error.
#include "control/lookahead.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "control/model_engage.h"
#include "unit/control/analytic_predictors.h"
#include "unit/control/synthetic_gp.h"

namespace rockex::control {
namespace {

// Records every call (inputs and whether gradients were asked); can fail
// from a given call on.
struct RecordingPredictor final : gp::BatchPredictor {
  explicit RecordingPredictor(gp::BatchPredictor& m) : inner(m) {}
  gp::BatchPredictor& inner;
  std::vector<Eigen::MatrixXd> inputs;
  std::vector<bool> gradients;
  int fail_from_call = 0;  // 1-based; 0: never
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool g, gp::BatchPrediction& out) override {
    inputs.push_back(in);
    gradients.push_back(g);
    if (fail_from_call > 0 && static_cast<int>(inputs.size()) >= fail_from_call) return {false, "injected failure"};
    return inner.Predict(in, g, out);
  }
};

LookaheadConfig Horizon(int h) {
  LookaheadConfig c;
  c.horizon = h;
  return c;
}

StateDomain DomainOf(const gp::RockMotionModel& m) {
  StateDomain d;
  d.min = m.input_min().head<5>();
  d.max = m.input_max().head<5>();
  return d;
}

// States over the synthetic data's range, and one outside it (clamped).
std::vector<RockState> States() {
  return {RockState(-0.04, 0.0, 0.1, 0.2, 0.09),   RockState(0.02, 0.03, -0.3, -0.5, 0.06),
          RockState(-0.12, -0.04, 0.4, 0.8, 0.11), RockState(0.0, 0.0, 0.0, 0.0, 0.085),
          RockState(0.04, -0.02, 0.2, 0.95, 0.07), RockState(0.3, 0.1, 1.0, 2.0, 0.3)};
}

// H = 1 gives what CaptureOptimizer gives, bit for bit: command, cost,
// prediction, Predict calls and rows, and the very same requests.
TEST(LookaheadPlanner, HorizonOneIsTheOneStepOptimizer) {
  auto gp = testing::MakeSyntheticGp();
  RecordingPredictor direct_model(*gp), planned_model(*gp);
  OptimizerConfig cfg;
  cfg.domain = DomainOf(*gp);
  CaptureOptimizer direct(direct_model, cfg), inside(planned_model, cfg);
  LookaheadPlanner planner(inside, {});
  for (const RockState& x : States()) {
    direct_model.inputs.clear();
    planned_model.inputs.clear();
    const OptimizeResult r = direct.Optimize(x);
    const LookaheadResult p = planner.Plan(x);
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_TRUE(p.step.ok) << p.step.error;
    EXPECT_EQ(p.step.u, r.u) << x.transpose();
    EXPECT_EQ(p.step.cost, r.cost);
    EXPECT_EQ(p.step.predicted_mean, r.predicted_mean);
    EXPECT_EQ(p.step.predicted_variance, r.predicted_variance);
    EXPECT_EQ(p.step.best_candidate_cost, r.best_candidate_cost);
    EXPECT_EQ(p.step.predict_calls, r.predict_calls);
    EXPECT_EQ(p.step.evaluations, r.evaluations);
    ASSERT_EQ(planned_model.inputs.size(), direct_model.inputs.size());
    for (std::size_t c = 0; c < direct_model.inputs.size(); ++c) {
      EXPECT_EQ(planned_model.inputs[c], direct_model.inputs[c]) << "call " << c;
    }
    ASSERT_EQ(p.sequence.size(), 1u);
    EXPECT_EQ(p.sequence[0], r.u);
    EXPECT_EQ(p.horizon_cost, r.cost);
    EXPECT_EQ(p.chosen, 0);
  }
  EXPECT_EQ(planner.max_predict_calls(), cfg.max_predict_calls);
}

// Asking Optimize for its alternatives changes nothing: H > 1 starts from
// the same requests and the same u* as H = 1.
TEST(LookaheadPlanner, LongerHorizonsStartWithTheOneStepRequests) {
  auto gp = testing::MakeSyntheticGp();
  RecordingPredictor one_model(*gp), two_model(*gp);
  OptimizerConfig cfg;
  cfg.domain = DomainOf(*gp);
  CaptureOptimizer one_opt(one_model, cfg), two_opt(two_model, cfg);
  LookaheadPlanner one(one_opt, {}), two(two_opt, Horizon(2));
  for (const RockState& x : States()) {
    one_model.inputs.clear();
    two_model.inputs.clear();
    const LookaheadResult a = one.Plan(x), b = two.Plan(x);
    ASSERT_TRUE(a.step.ok && b.step.ok) << b.step.error;
    ASSERT_EQ(two_model.inputs.size(), one_model.inputs.size() + 1);
    for (std::size_t c = 0; c < one_model.inputs.size(); ++c) EXPECT_EQ(two_model.inputs[c], one_model.inputs[c]);
    // The first move's step cost is J of that move, and u* leads the list.
    EXPECT_EQ(b.expected_distance_sq[0], b.step.cost);
    if (b.chosen == 0) {
      EXPECT_EQ(b.step.u, a.step.u);
    }
    EXPECT_LE(b.horizon_cost, b.one_step_horizon_cost);
  }
}

// Predict calls per Plan stay within max_predict_calls + H - 1; each later
// step is ONE request without gradients of K C 7 rows.
TEST(LookaheadPlanner, PredictCallsStayWithinTheDocumentedBound) {
  auto gp = testing::MakeSyntheticGp();
  RecordingPredictor model(*gp);
  OptimizerConfig cfg;
  cfg.domain = DomainOf(*gp);
  CaptureOptimizer opt(model, cfg);
  for (int h : {2, 3, 5}) {
    LookaheadConfig lc;
    lc.horizon = h;
    LookaheadPlanner planner(opt, lc);
    EXPECT_EQ(planner.max_predict_calls(), 5 + h - 1);
    for (const RockState& x : States()) {
      model.inputs.clear();
      model.gradients.clear();
      const LookaheadResult p = planner.Plan(x);
      ASSERT_TRUE(p.step.ok) << p.step.error;
      EXPECT_LE(p.step.predict_calls, planner.max_predict_calls());
      EXPECT_EQ(static_cast<int>(model.inputs.size()), p.step.predict_calls);
      long rows = 0;
      for (const auto& in : model.inputs) rows += in.rows();
      EXPECT_EQ(p.step.evaluations, rows);
      ASSERT_GE(p.first_moves, 1);
      EXPECT_LE(p.first_moves, lc.first_moves);
      const int later = static_cast<int>(model.inputs.size()) - (h - 1);
      for (int k = 0; k < h - 1; ++k) {
        EXPECT_EQ(model.inputs[later + k].rows(), p.first_moves * (lc.continuation_directions + 2) * 7) << h;
        EXPECT_FALSE(model.gradients[later + k]);
      }
      EXPECT_EQ(static_cast<int>(p.sequence.size()), h);
      EXPECT_EQ(static_cast<int>(p.expected_distance_sq.size()), h);
    }
  }
}

// The rock stays put, but the model is very unsure right in front of it
// (x_rb < 0.04 with |z_rb| < 4 mm): the one-step argmin (straight at the rock)
// ends there, and its next step is costly.
class TrapPredictor final : public testing::RowPredictor {
 public:
  static constexpr double kV0 = 1e-8, kTrapVariance = 1e-3;
  void Row(const Eigen::Matrix<double, 1, 8>& xi, Eigen::Vector3d& m, Eigen::Vector3d& v,
           Eigen::Matrix<double, 1, 24>& gm, Eigen::Matrix<double, 1, 24>&) const override {
    const double phi = xi(5), dl = xi(6);
    m << -dl * std::cos(phi), -dl * std::sin(phi), 0.0;
    const bool trap = xi(0) < 0.04 && std::abs(xi(1)) < 0.004;
    v << kV0 + (trap ? kTrapVariance : 0.0), kV0 + (trap ? kTrapVariance : 0.0), kV0;
    gm(0 * 8 + 5) = dl * std::sin(phi);
    gm(0 * 8 + 6) = -std::cos(phi);
    gm(1 * 8 + 5) = -dl * std::cos(phi);
    gm(1 * 8 + 6) = -std::sin(phi);
  }
};

TEST(LookaheadPlanner, PassesOverAFirstMoveThatLeadsIntoACostlyState) {
  TrapPredictor model;
  CaptureOptimizer opt(model, {});
  const RockState x(0.05, 0.0, 0.0, 0.0, 0.15);
  const LookaheadResult one = LookaheadPlanner(opt, {}).Plan(x);
  ASSERT_TRUE(one.step.ok);
  EXPECT_NEAR(one.step.u(ukf::kPhi), 0.0, 1e-3) << "one step: straight at the rock";
  EXPECT_NEAR(one.step.u(ukf::kDlB), 0.02, 1e-6);

  const LookaheadResult two = LookaheadPlanner(opt, Horizon(2)).Plan(x);
  ASSERT_TRUE(two.step.ok) << two.step.error;
  EXPECT_NE(two.chosen, 0);
  EXPECT_GT(std::abs(two.step.u(ukf::kPhi)), 0.2) << "two steps: around the unsure region";
  EXPECT_GE(std::abs(two.step.u(ukf::kDlB) * std::sin(two.step.u(ukf::kPhi))), 0.004) << "outside it";
  EXPECT_LT(two.horizon_cost, two.one_step_horizon_cost);
  // u*'s two-step cost holds the trap's variance; the chosen one does not.
  EXPECT_GT(two.one_step_horizon_cost, 2 * TrapPredictor::kTrapVariance);
  EXPECT_LT(two.horizon_cost, 2 * TrapPredictor::kTrapVariance);
  EXPECT_EQ(two.expected_distance_sq[0], two.step.cost);
  EXPECT_GT(two.step.cost, one.step.cost) << "worse now, better over the horizon";
  // The chosen second move heads back toward the rock (below the bucket's path).
  ASSERT_EQ(two.sequence.size(), 2u);
  EXPECT_LT(two.sequence[1](ukf::kPhi) * two.sequence[0](ukf::kPhi), 0.0);

  // Without the trap, the look-ahead keeps the one-step answer.
  testing::StillRockPredictor still(TrapPredictor::kV0);
  CaptureOptimizer still_opt(still, {});
  const LookaheadResult a = LookaheadPlanner(still_opt, {}).Plan(x);
  const LookaheadResult b = LookaheadPlanner(still_opt, Horizon(2)).Plan(x);
  ASSERT_TRUE(a.step.ok && b.step.ok);
  EXPECT_EQ(b.chosen, 0);
  EXPECT_EQ(b.step.u, a.step.u);
  EXPECT_EQ(b.step.cost, a.step.cost);
}

// The continuations: the previous move, the directions at dL_max, the dL_min
// move, all canonical and within the bounds and DthetaRange.
TEST(LookaheadPlanner, ContinuationsAreInsideTheBounds) {
  testing::StillRockPredictor model;
  OptimizerConfig cfg;
  cfg.domain.min << -1, -1, -1, -0.2, 0.0;
  cfg.domain.max << 1, 1, 1, 0.3, 1.0;
  CaptureOptimizer opt(model, cfg);
  LookaheadConfig lc = Horizon(2);
  lc.continuation_directions = 6;
  LookaheadPlanner planner(opt, lc);
  RockBelief b;
  b.mean << 0.1, 0.0, 0.0, 0.28, 0.15;  // 0.02 rad of rotation left
  const std::vector<Command> c = planner.Continuations(b, Command(0.4, 0.013, 0.05));
  ASSERT_EQ(c.size(), 8u);
  EXPECT_EQ(c[0](ukf::kPhi), 0.4);
  EXPECT_EQ(c[0](ukf::kDlB), 0.013);
  EXPECT_NEAR(c[0](ukf::kDthetaB), 0.02, 1e-15) << "the previous 0.05 cut to what is left";
  for (const Command& u : c) {
    EXPECT_GE(u(ukf::kPhi), -std::numbers::pi / 2);
    EXPECT_LE(u(ukf::kPhi), std::numbers::pi / 2);
    EXPECT_GE(u(ukf::kDthetaB), -0.05);
    EXPECT_LE(u(ukf::kDthetaB), 0.02);
  }
  for (int i = 1; i <= 6; ++i) EXPECT_EQ(c[i](ukf::kDlB), 0.02);
  EXPECT_EQ(c[7], Command(0.0, 0.0, 0.0));
  // A zero previous move comes back canonical (phi 0).
  EXPECT_EQ(planner.Continuations(b, Command(1.2, 0.0, 0.0))[0], Command(0.0, 0.0, 0.0));
}

TEST(LookaheadPlanner, BadInputIsAClearError) {
  testing::StillRockPredictor still;
  RecordingPredictor model(still);
  CaptureOptimizer opt(model, {});
  EXPECT_THROW(LookaheadPlanner(opt, Horizon(0)), std::invalid_argument);
  LookaheadConfig bad = Horizon(2);
  bad.first_moves = 0;
  EXPECT_THROW(LookaheadPlanner(opt, bad), std::invalid_argument);
  bad = Horizon(2);
  bad.continuation_directions = 0;
  EXPECT_THROW(LookaheadPlanner(opt, bad), std::invalid_argument);
  bad = Horizon(2);
  bad.first_move_separation_m = 0.0;
  EXPECT_THROW(LookaheadPlanner(opt, bad), std::invalid_argument);
  LookaheadPlanner planner(opt, Horizon(2));
  EXPECT_THROW(planner.Plan(RockState(0.1, std::nan(""), 0.0, 0.0, 0.15)), std::invalid_argument);
  EXPECT_THROW(planner.Plan(RockState(0.1, 0.0, INFINITY, 0.0, 0.15)), std::invalid_argument);
  EXPECT_TRUE(model.inputs.empty());

  const RockState x(0.1, 0.02, 0.0, 0.0, 0.15);
  // The model fails in the one-step search ...
  model.fail_from_call = 1;
  LookaheadResult r = planner.Plan(x);
  EXPECT_FALSE(r.step.ok);
  EXPECT_NE(r.step.error.find("injected failure"), std::string::npos) << r.step.error;
  EXPECT_EQ(r.step.predict_calls, 1);
  // ... or at the look-ahead's step 2.
  model.inputs.clear();
  model.fail_from_call = 0;
  const int one_step_calls = opt.Optimize(x).predict_calls;
  model.inputs.clear();
  model.fail_from_call = one_step_calls + 1;
  r = planner.Plan(x);
  EXPECT_FALSE(r.step.ok);
  EXPECT_NE(r.step.error.find("look-ahead step 2"), std::string::npos) << r.step.error;
  EXPECT_NE(r.step.error.find("injected failure"), std::string::npos) << r.step.error;
  EXPECT_EQ(r.step.predict_calls, one_step_calls + 1);
}

// The ENGAGE policy with H = 2 moves by the look-ahead's first move and
// says what it chose; a failure is a STOP with the reason.
TEST(LookaheadPlanner, EngagePolicyAppliesTheFirstMoveAndSaysWhy) {
  TrapPredictor model;
  CaptureOptimizer opt(model, {});
  ModelEngageConfig ec;
  ec.lookahead.horizon = 2;
  ModelEngagePolicy policy(opt, ec);
  ControllerInputs in;
  in.has_estimate = true;
  in.estimate = RockState(0.05, 0.0, 0.0, 0.0, 0.15);
  in.has_bucket = true;
  const EngageOutcome out = policy.Step(in, 0);
  ASSERT_EQ(out.kind, EngageOutcome::Kind::kMove) << out.reason;
  EXPECT_NE(out.reason.find("look-ahead H 2 chose"), std::string::npos) << out.reason;
  EXPECT_GE(std::abs(out.move.dz_m), 0.004) << "around the unsure region";
  ASSERT_TRUE(out.optimization.has_value());
  EXPECT_LE(out.optimization->predict_calls, 6);
  model.fail = true;
  const EngageOutcome stop = policy.Step(in, 1);
  EXPECT_EQ(stop.kind, EngageOutcome::Kind::kStop);
  EXPECT_NE(stop.reason.find("injected failure"), std::string::npos) << stop.reason;
  ec.lookahead.horizon = 0;
  EXPECT_THROW(ModelEngagePolicy(opt, ec), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::control
