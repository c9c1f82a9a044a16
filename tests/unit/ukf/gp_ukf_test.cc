// Tests for the GP-UKF (eq. 14-19) with analytic rock-motion models standing
// in for the GP: one batched Predict per step, lambda_r learnt only through
// cross-covariance, NIS consistency, predict failure, lost tracking.
#include "ukf/gp_ukf.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <random>

namespace rockex::ukf {
namespace {

// A "rock-motion model": y = [dL cos(phi) (a lambda - 1), dL sin(phi) (b lambda - 1), c dL lambda]
// with constant variance. For a known u it is linear in the state, so the
// GP-UKF on it is an exact Kalman filter.
class LinearInLengthPredictor final : public gp::BatchPredictor {
 public:
  LinearInLengthPredictor(double a, double b, double c, Eigen::Vector3d var) : a_(a), b_(b), c_(c), var_(var) {}
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool, gp::BatchPrediction& out) override {
    ++calls;
    last_rows = in.rows();
    min_input_length = in.col(kLambdaR).minCoeff();
    out.mean.resize(in.rows(), 3);
    out.variance.resize(in.rows(), 3);
    for (Eigen::Index i = 0; i < in.rows(); ++i) {
      out.mean.row(i) = Mean(in.row(i).transpose()).transpose();
      out.variance.row(i) = var_.transpose();
    }
    return {};
  }
  Eigen::Vector3d Mean(const Eigen::VectorXd& xi) const {
    const double lam = xi(4), phi = xi(5), dl = xi(6);
    return {dl * std::cos(phi) * (a_ * lam - 1.0), dl * std::sin(phi) * (b_ * lam - 1.0), c_ * dl * lam};
  }
  const Eigen::Vector3d& variance() const { return var_; }
  int calls = 0;
  Eigen::Index last_rows = 0;
  double min_input_length = 0.0;

 private:
  double a_, b_, c_;
  Eigen::Vector3d var_;
};

// Rock dragged along by a fraction k(lambda) = lambda / (lambda + 0.1) of the
// bucket motion: nonlinear in lambda, and in theta_b.
class DragPredictor final : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool, gp::BatchPrediction& out) override {
    out.mean.resize(in.rows(), 3);
    out.variance = Eigen::MatrixXd::Constant(in.rows(), 3, 4e-8);
    for (Eigen::Index i = 0; i < in.rows(); ++i) out.mean.row(i) = Mean(in.row(i).transpose()).transpose();
    return {};
  }
  static Eigen::Vector3d Mean(const Eigen::VectorXd& xi) {
    const double k = xi(4) / (xi(4) + 0.1);
    const double dl = xi(6), phi = xi(5);
    return {(k - 1.0) * dl * std::cos(phi), (0.5 * k - 1.0) * dl * std::sin(phi) + 0.002 * std::sin(xi(3)),
            0.3 * k * dl};
  }
};

class FailingPredictor final : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd&, bool, gp::BatchPrediction&) override {
    return {false, "model server timeout"};
  }
};

GpUkfConfig TestConfig() {
  GpUkfConfig cfg;
  cfg.measurement_variance = Eigen::Vector3d(1e-8, 1e-8, 1e-6);
  cfg.transition.bucket_angle_variance = 1e-8;
  return cfg;
}

RockCovariance InitialCovariance(double length_std_m) {
  RockCovariance p = RockCovariance::Zero();
  p.diagonal() << 1e-6, 1e-6, 1e-4, 1e-6, length_std_m * length_std_m;
  return p;
}

Command RandomCommand(std::mt19937& rng) {
  std::uniform_real_distribution<double> phi(-0.6, 0.6), dl(0.005, 0.02), dth(-0.02, 0.02);
  return {phi(rng), dl(rng), dth(rng)};
}

// Simulates the true system from the same model family and runs the filter;
// returns the final filter.
template <class Truth>
void Simulate(GpUkf& ukf, Truth&& truth_mean, const Eigen::Vector3d& process_var, RockState truth,
              const GpUkfConfig& cfg, int steps, std::mt19937& rng, std::vector<double>* nis = nullptr) {
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < steps; ++k) {
    const Command u = RandomCommand(rng);
    Eigen::Matrix<double, 8, 1> xi;
    xi << truth, u;
    const Eigen::Vector3d y = truth_mean(xi);
    for (int j = 0; j < 3; ++j) truth(j) += y(j) + std::sqrt(process_var(j)) * n01(rng);
    truth(kThetaB) += u(kDthetaB) + std::sqrt(cfg.transition.bucket_angle_variance) * n01(rng);
    RockMeasurement z;
    for (int j = 0; j < 3; ++j) z(j) = truth(j) + std::sqrt(cfg.measurement_variance(j)) * n01(rng);
    const GpUkfStepResult r = ukf.Step(u, z);
    ASSERT_TRUE(r.status.ok()) << r.status.error;
    ASSERT_TRUE(r.updated);
    if (nis != nullptr) nis->push_back(r.nis);
  }
}

// Every step sends all 2n+1 = 11 sigma points in ONE Predict call, without gradients.
TEST(GpUkf, OneBatchedPredictPerStep) {
  LinearInLengthPredictor model(2.0, 1.0, 0.5, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkf ukf(model, TestConfig());
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, 0.15), InitialCovariance(0.03));
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(ukf.Step(Command(0.1, 0.02, 0.0), RockMeasurement(0.1, 0.0, 0.0)).status.ok());
  EXPECT_EQ(model.calls, 5);
  EXPECT_EQ(ukf.predict_calls(), 5);
  EXPECT_EQ(model.last_rows, 11);
}

// The predicted mean is x + [GP_mu; dtheta_b; 0] and Q = diag(GP var, sigma_theta^2, 0) (eq. 16-17):
// with P tiny the predicted covariance is Q to first order.
TEST(GpUkf, PredictFollowsEquations16And17) {
  const Eigen::Vector3d var(4e-6, 9e-6, 1e-4);
  LinearInLengthPredictor model(2.0, 1.0, 0.5, var);
  GpUkfConfig cfg = TestConfig();
  cfg.transition.bucket_angle_variance = 2.5e-5;
  GpUkf ukf(model, cfg);
  const RockState x0(0.1, -0.02, 0.3, 0.2, 0.15);
  ukf.Initialize(x0, RockCovariance::Identity() * 1e-14);
  const Command u(0.4, 0.02, 0.05);
  ASSERT_TRUE(ukf.Predict(u).ok());
  Eigen::Matrix<double, 8, 1> xi;
  xi << x0, u;
  const Eigen::Vector3d y = model.Mean(xi);
  const RockState m = ukf.mean();
  EXPECT_NEAR(m(0), 0.1 + y(0), 1e-12);
  EXPECT_NEAR(m(1), -0.02 + y(1), 1e-12);
  EXPECT_NEAR(m(2), 0.3 + y(2), 1e-12);
  EXPECT_NEAR(m(3), 0.25, 1e-12);
  EXPECT_NEAR(m(4), 0.15, 1e-12);
  const RockCovariance p = ukf.covariance();
  EXPECT_NEAR(p(0, 0), 4e-6, 1e-12);
  EXPECT_NEAR(p(1, 1), 9e-6, 1e-12);
  EXPECT_NEAR(p(2, 2), 1e-4, 1e-12);
  EXPECT_NEAR(p(3, 3), 2.5e-5, 1e-12);
  EXPECT_NEAR(p(4, 4), 1e-14, 1e-15);
}

// subtract_target_noise: Q = max(GP var - 2R, GP var / 4) per output (the GP
// targets hold the mocap noise of two poses).
TEST(GpUkf, TargetNoiseIsTakenOutOfTheProcessNoise) {
  const Eigen::Vector3d var(4e-6, 9e-6, 1e-4);
  LinearInLengthPredictor model(2.0, 1.0, 0.5, var);
  GpUkfConfig cfg = TestConfig();
  cfg.measurement_variance = Eigen::Vector3d(1e-6, 4e-6, 1e-4);  // 2R: 2e-6, 8e-6, 2e-4
  cfg.subtract_target_noise = true;
  GpUkf ukf(model, cfg);
  ukf.Initialize(RockState(0.1, -0.02, 0.3, 0.2, 0.15), RockCovariance::Identity() * 1e-14);
  ASSERT_TRUE(ukf.Predict(Command(0.4, 0.02, 0.05)).ok());
  const RockCovariance p = ukf.covariance();
  EXPECT_NEAR(p(0, 0), 2e-6, 1e-12);         // 4e-6 - 2e-6
  EXPECT_NEAR(p(1, 1), 9e-6 / 4.0, 1e-12);   // 9e-6 - 8e-6 < 9e-6 / 4: the floor
  EXPECT_NEAR(p(2, 2), 1e-4 / 4.0, 1e-12);   // 1e-4 - 2e-4 < 0: the floor
  cfg.subtract_target_noise = false;
  GpUkf keep(model, cfg);
  keep.Initialize(RockState(0.1, -0.02, 0.3, 0.2, 0.15), RockCovariance::Identity() * 1e-14);
  ASSERT_TRUE(keep.Predict(Command(0.4, 0.02, 0.05)).ok());
  EXPECT_NEAR(keep.covariance()(0, 0), 4e-6, 1e-12);
}

// variance_scale multiplies the GP part of Q (after the target noise is
// taken out) and nothing else.
TEST(GpUkf, VarianceScaleMultipliesTheGpProcessNoiseOnly) {
  const Eigen::Vector3d var(4e-6, 9e-6, 1e-4);
  LinearInLengthPredictor model(2.0, 1.0, 0.5, var);
  GpUkfConfig cfg = TestConfig();
  cfg.measurement_variance = Eigen::Vector3d(1e-6, 4e-6, 1e-4);
  cfg.subtract_target_noise = true;
  cfg.transition.variance_scale = 2.5;
  GpUkf ukf(model, cfg);
  const RockCovariance p0 = RockCovariance::Identity() * 1e-14;
  ukf.Initialize(RockState(0.1, -0.02, 0.3, 0.2, 0.15), p0);
  ASSERT_TRUE(ukf.Predict(Command(0.4, 0.02, 0.05)).ok());
  const RockCovariance p = ukf.covariance();
  EXPECT_NEAR(p(0, 0), 2.5 * 2e-6, 1e-12);
  EXPECT_NEAR(p(1, 1), 2.5 * 9e-6 / 4.0, 1e-12);
  EXPECT_NEAR(p(2, 2), 2.5 * 1e-4 / 4.0, 1e-12);
  EXPECT_NEAR(p(3, 3), 1e-14 + cfg.transition.bucket_angle_variance, 1e-15);  // sigma_theta^2, unscaled
  EXPECT_NEAR(p(4, 4), 1e-14 + cfg.transition.length_variance, 1e-15);
  for (double bad : {0.0, -1.0, std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN()}) {
    cfg.transition.variance_scale = bad;
    EXPECT_THROW(GpUkf(model, cfg), std::invalid_argument) << bad;
  }
}

// Rock that does not move, with Var dx_rb = 1e-6 + 1e-3 x_rb^2 (quadratic, so the
// unscented average is exact): Q_xx is 1e-6 + 1e-3 x0^2 at the mean point, and
// 1e-6 + 1e-3 (x0^2 + P_xx) = E[Var] for the weighted mean.
class QuadraticVariancePredictor final : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool, gp::BatchPrediction& out) override {
    out.mean.setZero(in.rows(), 3);
    out.variance.setConstant(in.rows(), 3, 1e-6);
    out.variance.col(0) = (1e-6 + 1e-3 * in.col(0).array().square()).matrix();
    return {};
  }
};

TEST(GpUkf, ProcessNoiseModes) {
  QuadraticVariancePredictor model;
  const RockState x0(0.1, 0.0, 0.0, 0.0, 0.15);
  const RockCovariance p0 = InitialCovariance(0.03) * 100.0;  // P_xx = 1e-4
  for (ProcessNoiseMode mode : {ProcessNoiseMode::kAtMeanPoint, ProcessNoiseMode::kWeightedMean}) {
    GpUkfConfig cfg = TestConfig();
    cfg.transition.noise_mode = mode;
    GpUkf ukf(model, cfg);
    ukf.Initialize(x0, p0);
    ASSERT_TRUE(ukf.Predict(Command(0.0, 0.0, 0.0)).ok());
    const double q = mode == ProcessNoiseMode::kAtMeanPoint ? 1e-6 + 1e-3 * 0.01 : 1e-6 + 1e-3 * (0.01 + 1e-4);
    EXPECT_NEAR(ukf.covariance()(0, 0), 1e-4 + q, 1e-15);
    EXPECT_NEAR(ukf.covariance()(1, 1), 1e-4 + 1e-6, 1e-15);
  }
}

// With dx_rb depending on lambda_r, the estimate converges from 0.08 m to the true 0.15 m.
TEST(GpUkf, LengthConvergesThroughCrossCovariance) {
  DragPredictor model;
  GpUkfConfig cfg = TestConfig();
  GpUkf ukf(model, cfg);
  const RockState truth(0.1, 0.0, 0.0, 0.1, 0.15);
  RockState x0 = truth;
  x0(kLambdaR) = 0.08;
  ukf.Initialize(x0, InitialCovariance(0.05));
  std::mt19937 rng(42);
  Simulate(ukf, DragPredictor::Mean, Eigen::Vector3d::Constant(4e-8), truth, cfg, 80, rng);
  const double std_m = std::sqrt(ukf.covariance()(kLambdaR, kLambdaR));
  EXPECT_NEAR(ukf.mean()(kLambdaR), 0.15, 0.01);
  EXPECT_LT(std_m, 0.01);
  EXPECT_LT(std::abs(ukf.mean()(kLambdaR) - 0.15), 4.0 * std_m);
}

// With a model independent of lambda_r, no measurement moves lambda_r (mean nor variance).
TEST(GpUkf, LengthDoesNotMoveWithoutDependence) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkfConfig cfg = TestConfig();
  GpUkf ukf(model, cfg);
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, 0.12), InitialCovariance(0.04));
  std::mt19937 rng(3);
  Simulate(ukf, [&](const Eigen::VectorXd& xi) { return model.Mean(xi); }, model.variance(),
           RockState(0.1, 0.0, 0.0, 0.0, 0.2), cfg, 50, rng);
  EXPECT_NEAR(ukf.mean()(kLambdaR), 0.12, 1e-12);
  EXPECT_NEAR(ukf.covariance()(kLambdaR, kLambdaR), 0.04 * 0.04, 1e-14);
  EXPECT_LT(ukf.covariance().row(kLambdaR).head(4).cwiseAbs().maxCoeff(), 1e-14);
}

// Wilson-Hilferty chi-square quantile for probability matching z.
double ChiSquareQuantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

// On a correctly specified system (truth drawn from the prior, noise from the model),
// the mean NIS over 50 runs x 40 steps is inside the chi-square(3 * 2000) 95% interval,
// and the fraction of steps above the chi-square(3) 95% point is within its binomial 95% band.
TEST(GpUkf, NisIsChiSquareOnACorrectlySpecifiedSystem) {
  LinearInLengthPredictor model(2.0, 1.0, 0.5, Eigen::Vector3d(1e-7, 4e-8, 1e-6));
  GpUkfConfig cfg = TestConfig();
  cfg.measurement_variance = Eigen::Vector3d(1e-7, 1e-7, 1e-5);
  const RockState prior_mean(0.1, 0.0, 0.0, 0.0, 0.15);
  const RockCovariance prior_cov = InitialCovariance(0.03);
  const Eigen::Matrix<double, 5, 5> l = prior_cov.llt().matrixL();
  std::mt19937 rng(2024);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> nis;
  const int runs = 50, steps = 40;
  for (int run = 0; run < runs; ++run) {
    RockState truth = prior_mean + l * RockState::NullaryExpr([&] { return n01(rng); });
    GpUkf ukf(model, cfg);
    ukf.Initialize(prior_mean, prior_cov);
    Simulate(ukf, [&](const Eigen::VectorXd& xi) { return model.Mean(xi); }, model.variance(), truth, cfg, steps,
             rng, &nis);
  }
  ASSERT_EQ(nis.size(), static_cast<size_t>(runs * steps));
  double sum = 0.0;
  int above = 0;
  const double chi3_95 = 7.8147;
  for (double v : nis) {
    sum += v;
    above += v > chi3_95 ? 1 : 0;
  }
  const double dof = 3.0 * nis.size();
  EXPECT_GT(sum, ChiSquareQuantile(dof, -1.96));
  EXPECT_LT(sum, ChiSquareQuantile(dof, 1.96));
  const double n = nis.size(), sd = std::sqrt(n * 0.05 * 0.95);
  EXPECT_GT(above, n * 0.05 - 1.96 * sd);
  EXPECT_LT(above, n * 0.05 + 1.96 * sd);
}

// Predict failure (predictor !ok) is a status with the model's reason; the estimate is unchanged.
TEST(GpUkf, PredictFailureIsPropagated) {
  FailingPredictor model;
  GpUkf ukf(model, TestConfig());
  const RockState x0(0.1, 0.0, 0.0, 0.0, 0.15);
  ukf.Initialize(x0, InitialCovariance(0.03));
  const GpUkfStepResult r = ukf.Step(Command(0.0, 0.02, 0.0), RockMeasurement(0.1, 0.0, 0.0));
  EXPECT_EQ(r.status.code, FilterError::kModelFailed);
  EXPECT_NE(r.status.error.find("model server timeout"), std::string::npos);
  EXPECT_FALSE(r.predicted);
  EXPECT_FALSE(r.updated);
  EXPECT_EQ(ukf.mean(), x0);
  EXPECT_EQ(ukf.covariance(), InitialCovariance(0.03));
}

// Lost tracking: predict-only steps grow the position covariance by Q each step and report NaN NIS.
TEST(GpUkf, LostTrackingPredictsOnly) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-6, 2e-6, 1e-4));
  GpUkf ukf(model, TestConfig());
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, 0.15), InitialCovariance(0.03));
  double last_var = ukf.covariance()(0, 0);
  for (int k = 0; k < 5; ++k) {
    const GpUkfStepResult r = ukf.Step(Command(0.0, 0.02, 0.0), std::nullopt);
    ASSERT_TRUE(r.status.ok());
    EXPECT_TRUE(r.predicted);
    EXPECT_FALSE(r.updated);
    EXPECT_TRUE(std::isnan(r.nis));
    EXPECT_NEAR(ukf.covariance()(0, 0), last_var + 1e-6, 1e-15);
    last_var = ukf.covariance()(0, 0);
  }
  EXPECT_NEAR(ukf.mean()(0), 0.1 - 5 * 0.02, 1e-12);
}

// lambda_r stays >= min_length_m: measurements that pull it negative clamp the mean, and GP inputs are clamped.
TEST(GpUkf, LengthStaysPositive) {
  LinearInLengthPredictor model(5.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkfConfig cfg = TestConfig();
  cfg.transition.min_length_m = 0.02;
  GpUkf ukf(model, cfg);
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, 0.05), InitialCovariance(0.1));
  double x = 0.1;
  for (int k = 0; k < 10; ++k) {
    x -= 0.03;  // the rock moves back more than a lambda_r >= 0 rock could (dx_rb >= -dL)
    const GpUkfStepResult r = ukf.Step(Command(0.0, 0.02, 0.0), RockMeasurement(x, 0.0, 0.0));
    ASSERT_TRUE(r.status.ok());
    EXPECT_GE(ukf.mean()(kLambdaR), 0.02);
    EXPECT_GE(model.min_input_length, 0.02);
  }
  EXPECT_NEAR(ukf.mean()(kLambdaR), 0.02, 1e-12);
}

// Angles: theta_r near +pi measured near -pi gives a small innovation.
TEST(GpUkf, RockAngleInnovationIsWrapped) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkf ukf(model, TestConfig());
  ukf.Initialize(RockState(0.1, 0.0, 3.13, 0.0, 0.15), InitialCovariance(0.03));
  const GpUkfStepResult r = ukf.Step(Command(0.0, 0.0, 0.0), RockMeasurement(0.1, 0.0, -3.13));
  ASSERT_TRUE(r.status.ok());
  EXPECT_NEAR(r.innovation(2), 2 * M_PI - 6.26, 1e-9);
}

// The bucket's angle through the filter's own update (BucketAngleMeasurementModel):
// the scalar Kalman step on theta_b, lambda_r moved by its cross-covariance and
// projected into the range afterwards, as after a rock update.
TEST(GpUkf, BucketAngleUpdateIsTheKalmanStepThenTheLengthProjection) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkf ukf(model, TestConfig());
  RockCovariance p = InitialCovariance(0.03);
  p(kThetaB, kLambdaR) = p(kLambdaR, kThetaB) = 2e-5;  // |corr| = 0.67
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.01, 0.15), p);
  const LinearMeasurementModel angle = BucketAngleMeasurementModel(1e-6);
  UpdateInfo info;
  ASSERT_TRUE(ukf.Update(angle, Eigen::VectorXd::Constant(1, 0.012), &info).ok());
  const double s = p(kThetaB, kThetaB) + 1e-6;
  const RockState k = p.col(kThetaB) / s;
  const RockState expected = RockState(0.1, 0.0, 0.0, 0.01, 0.15) + k * 0.002;
  EXPECT_LT((ukf.mean() - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ukf.covariance() - (p - k * p.row(kThetaB))).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(info.innovation(0), 0.002, 1e-12);
  EXPECT_NEAR(info.nis, 0.002 * 0.002 / s, 1e-9);
  // An angle that pulls lambda_r above max_length_m: the mean is projected onto it.
  ASSERT_TRUE(ukf.Update(angle, Eigen::VectorXd::Constant(1, 0.5)).ok());
  EXPECT_DOUBLE_EQ(ukf.mean()(kLambdaR), ukf.config().transition.max_length_m);
  EXPECT_THROW(ukf.Update(angle, Eigen::VectorXd::Constant(1, std::nan(""))), std::invalid_argument);
}

// A new lambda_r range (a hot-swapped model): the mean is projected at once,
// the GP inputs are clamped to it from the next predict; a bad range changes nothing.
TEST(GpUkf, SetLengthRangeProjectsTheMeanAndClampsTheInputs) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkf ukf(model, TestConfig());
  ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, 0.2), InitialCovariance(0.03));
  const RockCovariance p = ukf.covariance();
  ukf.SetLengthRange(0.10, 0.18);
  EXPECT_DOUBLE_EQ(ukf.mean()(kLambdaR), 0.18);
  EXPECT_EQ(ukf.covariance(), p) << "the projection leaves the covariance";
  ASSERT_TRUE(ukf.Predict(Command(0.0, 0.01, 0.0)).ok());
  EXPECT_GE(model.min_input_length, 0.10) << "sigma points spread +-sqrt(5) 0.03 m, clamped";
  EXPECT_THROW(ukf.SetLengthRange(0.15, 0.15), std::invalid_argument) << "an empty range";
  EXPECT_THROW(ukf.SetLengthRange(0.2, 0.1), std::invalid_argument);
  EXPECT_THROW(ukf.SetLengthRange(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(ukf.SetLengthRange(0.1, std::nan("")), std::invalid_argument);
  EXPECT_DOUBLE_EQ(ukf.config().transition.min_length_m, 0.10);
  EXPECT_DOUBLE_EQ(ukf.config().transition.max_length_m, 0.18);
}

TEST(GpUkf, BadConfigurationThrows) {
  LinearInLengthPredictor model(0.0, 0.0, 0.0, Eigen::Vector3d(1e-8, 1e-8, 1e-6));
  GpUkfConfig cfg = TestConfig();
  cfg.measurement_variance(0) = 0.0;
  EXPECT_THROW(GpUkf(model, cfg), std::invalid_argument);
  cfg = TestConfig();
  cfg.transition.min_length_m = -0.1;
  EXPECT_THROW(GpUkf(model, cfg), std::invalid_argument);
  GpUkf ukf(model, TestConfig());
  EXPECT_THROW(ukf.Initialize(RockState(0.1, 0.0, 0.0, 0.0, -0.1), InitialCovariance(0.03)), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::ukf
