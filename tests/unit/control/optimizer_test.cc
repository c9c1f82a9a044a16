// Tests for the batched capture optimizer (eq. 20) on analytic models whose
// optimum is known.
#include "control/optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlopt.hpp>
#include <numbers>

#include "rig/features.h"
#include "unit/control/analytic_predictors.h"

namespace rockex::control {
namespace {

using testing::DoubleWellPredictor;
using testing::StillRockPredictor;

// Any direction of motion, not only the forward ones the default allows.
OptimizerConfig FullCircle() {
  OptimizerConfig cfg;
  cfg.bounds.phi_min_rad = -std::numbers::pi;
  cfg.bounds.phi_max_rad = std::numbers::pi;
  return cfg;
}

// Records every input row it is asked for; the rock does not move.
struct RecordingPredictor final : gp::BatchPredictor {
  StillRockPredictor inner{1e-6};
  Eigen::MatrixXd asked;
  gp::PredictStatus Predict(const Eigen::MatrixXd& inputs, bool want_gradient, gp::BatchPrediction& out) override {
    asked.conservativeResize(asked.rows() + inputs.rows(), gp::kInputDim);
    asked.bottomRows(inputs.rows()) = inputs;
    return inner.Predict(inputs, want_gradient, out);
  }
};

// Fig. 7: when moving reduces the distance, the optimum is dL = dL_max toward the rock.
TEST(CaptureOptimizer, OptimumAtMaxStepTowardTheRock) {
  StillRockPredictor model(1e-6);
  CaptureOptimizer opt(model, FullCircle());
  for (const auto& [x, z] : {std::pair{0.1, 0.05}, std::pair{0.06, -0.04}, std::pair{-0.05, 0.08}}) {
    const OptimizeResult r = opt.Optimize(RockState(x, z, 0.0, 0.0, 0.15));
    ASSERT_TRUE(r.ok) << r.error;
    const double dist = std::hypot(x, z);
    EXPECT_NEAR(r.u(1), 0.02, 1e-6);
    EXPECT_NEAR(r.u(0), std::atan2(z, x), 1e-4);
    EXPECT_NEAR(r.cost, (dist - 0.02) * (dist - 0.02) + 2e-6, 1e-10);
    EXPECT_LE(r.predict_calls, 5);
    EXPECT_LE(r.cost, r.best_candidate_cost);
  }
}

// The optimizer scores the xi the estimator will build from the command it
// sends: phi is 0 in every row with dL_b = 0 (the estimator cannot recover a
// direction from a zero move), the reported u is the canonical one, and the
// move (dx, dz, dtheta) read back through rig::ToAction gives that u. A
// rock behind a forward-only bucket makes the zero move the optimum.
TEST(CaptureOptimizer, ScoresTheInputTheEstimatorBuildsFromTheMove) {
  for (const double x : {-0.05, 0.1}) {
    RecordingPredictor model;
    CaptureOptimizer opt(model, {});
    const OptimizeResult r = opt.Optimize(RockState(x, 0.0, 0.0, 0.0, 0.15));
    ASSERT_TRUE(r.ok) << r.error;
    int zero_rows = 0;
    for (Eigen::Index i = 0; i < model.asked.rows(); ++i) {
      if (model.asked(i, 6) != 0.0) continue;
      ++zero_rows;
      EXPECT_EQ(model.asked(i, 5), 0.0) << "a zero move scored with phi " << model.asked(i, 5);
    }
    EXPECT_GT(zero_rows, 0);
    const rig::BucketMotion m = rig::ToMotion({r.u(0), r.u(1), r.u(2)});
    const rig::BucketAction back = rig::ToAction(m);
    EXPECT_NEAR(back.phi_rad, r.u(0), 1e-12) << x;
    EXPECT_NEAR(back.dL_b_m, r.u(1), 1e-15) << x;
    EXPECT_EQ(back.dtheta_b_rad, r.u(2)) << x;
    if (x < 0) {
      EXPECT_EQ(r.u(1), 0.0) << "rock behind: the zero move";
      EXPECT_EQ(r.u(0), 0.0);
    }
  }
}

// Rock closer than dL_max: the optimum is interior, dL = r_R, J = 2 Var.
TEST(CaptureOptimizer, InteriorOptimumWhenCloserThanMaxStep) {
  StillRockPredictor model(1e-6);
  CaptureOptimizer opt(model, {});
  const OptimizeResult r = opt.Optimize(RockState(0.008, -0.006, 0.0, 0.0, 0.15));
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.u(1), 0.01, 1e-5);
  EXPECT_NEAR(r.u(0), std::atan2(-0.006, 0.008), 2e-3);
  EXPECT_NEAR(r.cost, 2e-6, 1e-10);
  EXPECT_LE(r.predict_calls, 5);
  EXPECT_EQ(model.calls, r.predict_calls);
}

// dl_min_m > 0: the bucket always advances. The unconstrained optimum
// (dL = r_R = 0.01) is below the bound, so the optimum is dL = dl_min on the
// same direction; every command evaluated respects the bound.
TEST(CaptureOptimizer, MinimumStepIsABound) {
  StillRockPredictor model(1e-6);
  OptimizerConfig cfg;
  cfg.bounds.dl_min_m = 0.015;
  CaptureOptimizer opt(model, cfg);
  const OptimizeResult r = opt.Optimize(RockState(0.008, -0.006, 0.0, 0.0, 0.15));
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.u(1), 0.015, 1e-9);
  EXPECT_NEAR(r.u(0), std::atan2(-0.006, 0.008), 2e-3);
  EXPECT_NEAR(r.cost, 0.005 * 0.005 + 2e-6, 1e-9);
  EXPECT_GE(model.min_dl_seen, 0.015 - 1e-12);
}

double DoubleWellCost(const std::vector<double>& u, std::vector<double>& grad, void* data) {
  auto* model = static_cast<DoubleWellPredictor*>(data);
  Eigen::Matrix<double, 1, 8> xi;
  xi << 0.1, 0.05, 0.0, 0.0, 0.15, u[0], u[1], u[2];
  gp::BatchPrediction p;
  model->Predict(xi, true, p);
  if (!grad.empty()) {
    for (int k = 0; k < 3; ++k) grad[k] = p.variance_gradient(0, 5 + k) + p.variance_gradient(0, 8 + 5 + k);
  }
  return 0.1 * 0.1 + 0.05 * 0.05 + p.variance(0, 0) + p.variance(0, 1);
}

// Multi-modal cost: a local method from the default start (phi = 0, dL = dL_max / 2, dtheta = 0)
// ends in the local well near phi ~ 0.1; the optimizer finds the global one at (-2, 0.015, 0.03).
TEST(CaptureOptimizer, FindsGlobalOptimumOfMultiModalCost) {
  DoubleWellPredictor model;
  // Reference: pure local SLSQP on the true cost (one model call per evaluation).
  nlopt::opt local(nlopt::LD_SLSQP, 3);
  local.set_lower_bounds({-std::numbers::pi, 0.0, -0.05});
  local.set_upper_bounds({std::numbers::pi, 0.02, 0.05});
  local.set_min_objective(DoubleWellCost, &model);
  local.set_xtol_rel(1e-10);
  local.set_maxeval(500);
  std::vector<double> u0 = {0.0, 0.01, 0.0};
  double local_cost = 0.0;
  local.optimize(u0, local_cost);
  const double global_cost = 0.1 * 0.1 + 0.05 * 0.05 + 2 * DoubleWellPredictor::kV0;
  ASSERT_GT(u0[0], -0.5) << "the reference local method should stay in the local well";
  ASSERT_GT(local_cost - global_cost, 1e-4);
  model.calls = 0;

  CaptureOptimizer opt(model, FullCircle());
  const OptimizeResult r = opt.Optimize(RockState(0.1, 0.05, 0.0, 0.0, 0.15));
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.u(0), DoubleWellPredictor::kPg, 0.01);
  EXPECT_NEAR(r.u(1), DoubleWellPredictor::kDlStar, 5e-4);
  EXPECT_NEAR(r.u(2), DoubleWellPredictor::kDthStar, 3e-3);
  EXPECT_LT(r.cost - global_cost, 1e-3 * (local_cost - global_cost));
  EXPECT_LE(r.predict_calls, 5);
  EXPECT_EQ(model.calls, r.predict_calls);
}

// Never more Predict calls than configured, every call batched and with gradients.
TEST(CaptureOptimizer, RespectsCallBudget) {
  DoubleWellPredictor model;
  OptimizerConfig cfg;
  cfg.max_predict_calls = 2;
  cfg.candidate_count = 64;
  CaptureOptimizer opt(model, cfg);
  const OptimizeResult r = opt.Optimize(RockState(0.1, 0.05, 0.0, 0.0, 0.15));
  ASSERT_TRUE(r.ok);
  EXPECT_LE(r.predict_calls, 2);
  EXPECT_EQ(model.calls, r.predict_calls);
  EXPECT_EQ(r.evaluations, model.rows);
  EXPECT_GE(r.evaluations, 64);
  EXPECT_EQ(opt.total_predict_calls(), r.predict_calls);
}

TEST(CaptureOptimizer, CandidatesAreInsideBounds) {
  StillRockPredictor model;
  OptimizerConfig cfg;
  cfg.bounds.dtheta_min_rad = -0.1;
  cfg.bounds.dtheta_max_rad = 0.02;
  CaptureOptimizer opt(model, cfg);
  const Eigen::MatrixXd& c = opt.candidates();
  ASSERT_EQ(c.rows(), 128);
  // Forward motions by default (what the model is trained on).
  EXPECT_GE(c.col(0).minCoeff(), -std::numbers::pi / 2);
  EXPECT_LE(c.col(0).maxCoeff(), std::numbers::pi / 2);
  EXPECT_GE(c.col(1).minCoeff(), 0.0);
  EXPECT_LE(c.col(1).maxCoeff(), 0.02);
  EXPECT_GE(c.col(2).minCoeff(), -0.1);
  EXPECT_LE(c.col(2).maxCoeff(), 0.02);
  EXPECT_EQ((c.col(1).array() == 0.02).count(), 16);
}

// Outside the model's domain the GP is asked at the clamped state, and the
// bucket is not rotated further out of the trained theta_b range.
TEST(CaptureOptimizer, QueriesTheModelInsideItsDomain) {
  RecordingPredictor model;
  OptimizerConfig cfg;
  cfg.domain.min << 0.0, -0.05, -1.0, -0.2, 0.10;
  cfg.domain.max << 0.3, 0.08, 1.0, 0.3, 0.18;
  CaptureOptimizer opt(model, cfg);
  // lambda 0.45 (out of range), theta_b 0.28: only 0.02 rad of rotation left.
  const OptimizeResult r = opt.Optimize(RockState(0.12, 0.01, 0.2, 0.28, 0.45));
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_GT(model.asked.rows(), 100);
  EXPECT_TRUE((model.asked.col(ukf::kLambdaR).array() == 0.18).all());
  EXPECT_TRUE((model.asked.col(ukf::kThetaB).array() == 0.28).all());
  EXPECT_TRUE((model.asked.col(ukf::kXrb).array() == 0.12).all());
  EXPECT_LE(model.asked.col(5 + ukf::kDthetaB).maxCoeff(), 0.02 + 1e-12);
  EXPECT_GE(model.asked.col(5 + ukf::kDthetaB).minCoeff(), -0.05 - 1e-12);
  EXPECT_LE(r.u(ukf::kDthetaB), 0.02 + 1e-12);
  // The still rock is still reached at dL_max (J uses the true x_rb, z_rb).
  EXPECT_NEAR(r.u(ukf::kDlB), 0.02, 1e-6);
  EXPECT_NEAR(r.u(ukf::kPhi), std::atan2(0.01, 0.12), 1e-3);

  // theta_b far above the range: every command rotates back by the most allowed.
  model.asked.resize(0, gp::kInputDim);
  const OptimizeResult back = opt.Optimize(RockState(0.12, 0.01, 0.2, 3.0, 0.15));
  ASSERT_TRUE(back.ok);
  EXPECT_TRUE((model.asked.col(5 + ukf::kDthetaB).array() == -0.05).all());
  EXPECT_TRUE((model.asked.col(ukf::kThetaB).array() == 0.3).all());
  EXPECT_EQ(back.u(ukf::kDthetaB), -0.05);

  StateDomain bad;
  bad.min(0) = 1.0;
  bad.max(0) = 0.0;
  EXPECT_THROW(opt.set_domain(bad), std::invalid_argument);
}

TEST(CaptureOptimizer, PredictFailureIsReported) {
  StillRockPredictor model;
  model.fail = true;
  CaptureOptimizer opt(model, {});
  const OptimizeResult r = opt.Optimize(RockState(0.1, 0.0, 0.0, 0.0, 0.15));
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("injected failure"), std::string::npos);
  EXPECT_EQ(r.predict_calls, 1);
}

TEST(CaptureOptimizer, BadConfigThrows) {
  StillRockPredictor model;
  OptimizerConfig cfg;
  cfg.bounds.dl_max_m = 0.0;
  EXPECT_THROW(CaptureOptimizer(model, cfg), std::invalid_argument);
  cfg = {};
  cfg.candidate_count = 4;
  EXPECT_THROW(CaptureOptimizer(model, cfg), std::invalid_argument);
  cfg = {};
  cfg.bounds.dl_min_m = 0.03;  // above dl_max
  EXPECT_THROW(CaptureOptimizer(model, cfg), std::invalid_argument);
  cfg.bounds.dl_min_m = -0.01;
  EXPECT_THROW(CaptureOptimizer(model, cfg), std::invalid_argument);
  cfg = {};
  cfg.bounds.dtheta_min_rad = 1.0;
  EXPECT_THROW(CaptureOptimizer(model, cfg), std::invalid_argument);
  CaptureOptimizer opt(model, {});
  EXPECT_THROW(opt.Optimize(RockState::Constant(std::nan(""))), std::invalid_argument);
}

// A z-weighted metric: the optimum at dL_max is the direction minimising
// (x - dL cos phi)^2 + w (z - dL sin phi)^2 (found here by a fine scan), which
// climbs more steeply toward a rock above than the Euclidean atan2(z, x).
TEST(CaptureOptimizer, WeightedMetricOptimumMinimisesTheWeightedDistance) {
  StillRockPredictor model(1e-6);
  OptimizerConfig cfg = FullCircle();
  cfg.metric.z_weight = 4.0;
  CaptureOptimizer opt(model, cfg);
  const double x = 0.1, z = 0.05, dl = 0.02;
  const OptimizeResult r = opt.Optimize(RockState(x, z, 0.0, 0.0, 0.15));
  ASSERT_TRUE(r.ok) << r.error;
  double best_phi = 0.0, best = 1e9;
  for (double phi = -1.0; phi <= 1.5; phi += 1e-5) {
    const double j = (x - dl * std::cos(phi)) * (x - dl * std::cos(phi)) + 4.0 * (z - dl * std::sin(phi)) * (z - dl * std::sin(phi));
    if (j < best) best = j, best_phi = phi;
  }
  EXPECT_NEAR(r.u(1), dl, 1e-6);
  EXPECT_NEAR(r.u(0), best_phi, 1e-3);
  EXPECT_GT(r.u(0), std::atan2(z, x) + 0.1);
  EXPECT_NEAR(r.cost, best + 1e-6 + 4.0 * 1e-6, 1e-9);
  OptimizerConfig bad;
  bad.metric.z_weight = 0.0;
  EXPECT_THROW(CaptureOptimizer(model, bad), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::control
