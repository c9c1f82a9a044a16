// Tests for the unscented GP rollout (gp_rollout.h): a point belief gives
// J of eq. 21-22 exactly, two steps agree with a Monte Carlo rollout of the
// same GP, one Predict per batch, bad input is an error.
#include "control/gp_rollout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "unit/control/analytic_predictors.h"
#include "unit/control/synthetic_gp.h"

namespace rockex::control {
namespace {

// A point belief: the step is J of eq. 21-22, bit for bit, from one row,
// and equals FromPrediction on the same prediction.
TEST(GpRollout, PointBeliefGivesTheCaptureCost) {
  auto gp = testing::MakeSyntheticGp();
  GpRollout rollout(*gp);
  const RockState x(-0.04, 0.01, 0.1, 0.2, 0.09);
  const Command u(0.3, 0.015, 0.02);
  std::vector<BeliefStep> out;
  ASSERT_TRUE(rollout.Step({RockBelief{x, Eigen::Matrix3d::Zero()}}, {u}, StateDomain{}, out).ok);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(rollout.predict_calls(), 1);
  EXPECT_EQ(rollout.rows(), 1);

  gp::BatchPrediction p;
  ASSERT_TRUE(gp->Predict(BuildGpInput(x, u), false, p).ok);
  const Eigen::Vector3d mean = p.mean.row(0).transpose(), var = p.variance.row(0).transpose();
  EXPECT_EQ(out[0].expected_distance_sq, CaptureCost(x(0), x(1), mean, var));
  EXPECT_EQ(out[0].next.mean(ukf::kXrb), x(0) + mean(0));
  EXPECT_EQ(out[0].next.mean(ukf::kZrb), x(1) + mean(1));
  EXPECT_EQ(out[0].next.mean(ukf::kThetaB), 0.2 + 0.02);
  EXPECT_EQ(out[0].next.mean(ukf::kLambdaR), 0.09);
  EXPECT_EQ(out[0].next.covariance, Eigen::Matrix3d(var.asDiagonal()));
  const BeliefStep same = GpRollout::FromPrediction(x, u, mean, var);
  EXPECT_EQ(same.expected_distance_sq, out[0].expected_distance_sq);
  EXPECT_EQ(same.next.mean, out[0].next.mean);
  EXPECT_EQ(same.next.covariance, out[0].next.covariance);
}

// Sample mean, variance and their standard errors of one column of draws.
struct Moments {
  double mean = 0, var = 0, se_mean = 0, se_var = 0;
};
Moments MomentsOf(const Eigen::VectorXd& v) {
  const double n = static_cast<double>(v.size());
  Moments m;
  m.mean = v.mean();
  const Eigen::ArrayXd c = v.array() - m.mean;
  m.var = c.square().sum() / (n - 1);
  const double m4 = c.pow(4).mean();
  m.se_mean = std::sqrt(m.var / n);
  m.se_var = std::sqrt(std::max(m4 - m.var * m.var, 0.0) / n);
  return m;
}

// Two steps of the unscented rollout against 40000 Monte Carlo rollouts of
// the same GP, each drawing the step's motion from the GP's predictive
// Gaussian at the sample's own state. Tolerance: 4 standard errors of the
// Monte Carlo estimate (from its own samples), so a correct propagation
// fails with probability < 1e-4 per check; the unscented transform's own
// error is far smaller here (a belief ~2 mm wide against length scales of
// 30 mm: the fourth-order terms it misses are ~1e-7 m, the mean's standard
// error ~1e-5 m). That the check can fail: the step-2 GP variance and the
// step-1 spread it must add are each many tolerances large (asserted).
TEST(GpRollout, TwoStepsMatchAMonteCarloRolloutOfTheSameGp) {
  auto gp = testing::MakeSyntheticGp();
  GpRollout rollout(*gp);
  const RockState x0(-0.04, 0.0, 0.1, 0.2, 0.09);
  const Command u1(0.3, 0.015, 0.02), u2(-0.4, 0.012, -0.03);
  std::vector<BeliefStep> s1, s2;
  ASSERT_TRUE(rollout.Step({RockBelief{x0, Eigen::Matrix3d::Zero()}}, {u1}, StateDomain{}, s1).ok);
  ASSERT_TRUE(rollout.Step({s1[0].next}, {u2}, StateDomain{}, s2).ok);
  EXPECT_EQ(rollout.predict_calls(), 2);
  EXPECT_EQ(rollout.rows(), 1 + 7);
  const RockBelief& ut = s2[0].next;

  constexpr int kSamples = 40000;
  std::mt19937_64 rng(20261218);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Step 1: one state, one prediction.
  gp::BatchPrediction p;
  ASSERT_TRUE(gp->Predict(BuildGpInput(x0, u1), false, p).ok);
  Eigen::MatrixXd x1(kSamples, 5), in2(kSamples, 8);
  for (int i = 0; i < kSamples; ++i) {
    RockState x = x0;
    for (int j = 0; j < 3; ++j) x(j) += p.mean(0, j) + std::sqrt(p.variance(0, j)) * normal(rng);
    x(ukf::kThetaB) += u1(ukf::kDthetaB);
    x1.row(i) = x.transpose();
    in2.row(i) = BuildGpInput(x, u2);
  }
  // Step 2: each sample from its own state.
  ASSERT_TRUE(gp->Predict(in2, false, p).ok);
  Eigen::MatrixXd x2 = x1.leftCols(3);
  for (int i = 0; i < kSamples; ++i) {
    for (int j = 0; j < 3; ++j) x2(i, j) += p.mean(i, j) + std::sqrt(p.variance(i, j)) * normal(rng);
  }
  for (int j = 0; j < 3; ++j) {
    const Moments m = MomentsOf(x2.col(j));
    EXPECT_NEAR(ut.mean(j), m.mean, 4 * m.se_mean) << "mean of state " << j;
    EXPECT_NEAR(ut.covariance(j, j), m.var, 4 * m.se_var) << "variance of state " << j;
    // The check sees the terms: the expected step-2 GP variance, and the
    // variance carried over from step 1.
    EXPECT_GT(p.variance.col(j).mean(), 10 * m.se_var) << j;
    EXPECT_GT(s1[0].next.covariance(j, j), 10 * m.se_var) << j;
  }
  // Covariance of x_rb and z_rb (the GP couples them through the state).
  const Eigen::ArrayXd cx = x2.col(0).array() - x2.col(0).mean(), cz = x2.col(1).array() - x2.col(1).mean();
  const Eigen::VectorXd prod = (cx * cz).matrix();
  const Moments c = MomentsOf(prod);
  EXPECT_NEAR(ut.covariance(0, 1), c.mean * kSamples / (kSamples - 1.0), 4 * c.se_mean);
  // The expected squared distance after step 2.
  const Eigen::VectorXd d2 = (x2.col(0).array().square() + x2.col(1).array().square()).matrix();
  const Moments d = MomentsOf(d2);
  EXPECT_NEAR(s2[0].expected_distance_sq, d.mean, 4 * d.se_mean);
  // The exact parts.
  EXPECT_DOUBLE_EQ(ut.mean(ukf::kThetaB), 0.2 + 0.02 - 0.03);
  EXPECT_EQ(ut.mean(ukf::kLambdaR), 0.09);
}

// Every pair of a batch in one Predict; the rows of each pair are the ones
// of its own belief (the pairs do not mix).
TEST(GpRollout, ABatchIsOnePredictAndEqualsThePairsAlone) {
  auto gp = testing::MakeSyntheticGp();
  GpRollout batched(*gp), single(*gp);
  RockBelief wide{RockState(-0.03, 0.01, 0.0, 0.1, 0.08), Eigen::Matrix3d::Zero()};
  wide.covariance.diagonal() << 4e-6, 2e-6, 1e-4;
  wide.covariance(0, 1) = wide.covariance(1, 0) = 1e-6;
  const RockBelief point{RockState(-0.05, -0.01, 0.2, 0.0, 0.1), Eigen::Matrix3d::Zero()};
  const std::vector<RockBelief> beliefs = {wide, point, wide};
  const std::vector<Command> moves = {Command(0.2, 0.02, 0.0), Command(-0.5, 0.01, 0.03), Command(1.0, 0.0, -0.02)};
  std::vector<BeliefStep> all;
  ASSERT_TRUE(batched.Step(beliefs, moves, StateDomain{}, all).ok);
  EXPECT_EQ(batched.predict_calls(), 1);
  EXPECT_EQ(batched.rows(), 7 + 1 + 7);
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    std::vector<BeliefStep> one;
    ASSERT_TRUE(single.Step({beliefs[i]}, {moves[i]}, StateDomain{}, one).ok);
    // Equal up to rounding: the GP's arithmetic differs with the batch's size.
    const double scale = all[i].next.covariance.cwiseAbs().maxCoeff();
    EXPECT_NEAR(one[0].expected_distance_sq, all[i].expected_distance_sq, 1e-12 * all[i].expected_distance_sq) << i;
    EXPECT_LT((one[0].next.mean - all[i].next.mean).cwiseAbs().maxCoeff(), 1e-15) << i;
    EXPECT_LT((one[0].next.covariance - all[i].next.covariance).cwiseAbs().maxCoeff(), 1e-12 * scale) << i;
  }
}

// The model is asked at sigma points clamped into the domain, with the
// canonical action (phi 0 for a zero move); the belief itself is not clamped.
TEST(GpRollout, AsksTheModelInsideItsDomain) {
  struct Recording final : gp::BatchPredictor {
    testing::StillRockPredictor inner{1e-6};
    Eigen::MatrixXd asked;
    gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool g, gp::BatchPrediction& out) override {
      asked = in;
      return inner.Predict(in, g, out);
    }
  } model;
  GpRollout rollout(model);
  StateDomain domain;
  domain.min << 0.0, -0.05, -1.0, -0.2, 0.10;
  domain.max << 0.3, 0.08, 1.0, 0.3, 0.18;
  RockBelief b{RockState(-0.01, 0.0, 0.0, 0.0, 0.45), Eigen::Matrix3d::Zero()};
  b.covariance.diagonal() << 1e-4, 1e-4, 1e-2;
  std::vector<BeliefStep> out;
  ASSERT_TRUE(rollout.Step({b}, {Command(0.7, 0.0, 0.01)}, domain, out).ok);
  ASSERT_EQ(model.asked.rows(), 7);
  EXPECT_GE(model.asked.col(ukf::kXrb).minCoeff(), 0.0);
  EXPECT_TRUE((model.asked.col(ukf::kLambdaR).array() == 0.18).all());
  EXPECT_TRUE((model.asked.col(5).array() == 0.0).all()) << "zero move scored with phi 0";
  EXPECT_EQ(out[0].next.mean(ukf::kLambdaR), 0.45);
  EXPECT_LT(out[0].next.mean(ukf::kXrb), 0.0);
}

TEST(GpRollout, BadInputIsAnErrorAndAFailedPredictAStatus) {
  testing::StillRockPredictor model;
  GpRollout rollout(model);
  const RockBelief b{RockState(0.1, 0.0, 0.0, 0.0, 0.15), Eigen::Matrix3d::Zero()};
  std::vector<BeliefStep> out;
  EXPECT_THROW(rollout.Step({}, {}, StateDomain{}, out), std::invalid_argument);
  EXPECT_THROW(rollout.Step({b, b}, {Command::Zero()}, StateDomain{}, out), std::invalid_argument);
  RockBelief nan = b;
  nan.mean(2) = std::nan("");
  EXPECT_THROW(rollout.Step({nan}, {Command::Zero()}, StateDomain{}, out), std::invalid_argument);
  RockBelief asym = b;
  asym.covariance << 1e-4, 5e-5, 0, 0, 1e-4, 0, 0, 0, 1e-4;
  EXPECT_THROW(rollout.Step({asym}, {Command::Zero()}, StateDomain{}, out), std::invalid_argument);
  EXPECT_THROW(GpRollout(model, ukf::SigmaPointParams{2.0, 2.0, 0.0}), std::invalid_argument);
  EXPECT_EQ(rollout.predict_calls(), 0);

  RockBelief indefinite = b;
  indefinite.covariance.diagonal() << 1e-4, -1e-4, 1e-4;
  gp::PredictStatus st = rollout.Step({indefinite}, {Command::Zero()}, StateDomain{}, out);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.error.find("positive definite"), std::string::npos) << st.error;
  EXPECT_EQ(rollout.predict_calls(), 0) << "no model call for a belief that has no sigma points";

  model.fail = true;
  st = rollout.Step({b}, {Command::Zero()}, StateDomain{}, out);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.error.find("injected failure"), std::string::npos) << st.error;
}

}  // namespace
}  // namespace rockex::control
