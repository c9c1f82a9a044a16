// Maximum-likelihood fitting: an irrelevant input gets a long length scale,
// the NLL drops, and the reported raw-unit hyperparameters reproduce the NLL.
#include "gp/training.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gp/marginal_likelihood.h"
#include "gp/rock_motion_model.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

// y = sin(3 x0) + 0.5 x1^2 + noise; x2 is irrelevant. Input 1 is in
// millimetre-like units (x 0.001) to check the raw-unit conversion.
void MakeData(int n, Eigen::MatrixXd& x, Eigen::VectorXd& y) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> e(0.0, 0.02);
  x.resize(n, 3);
  y.resize(n);
  for (int i = 0; i < n; ++i) {
    x(i, 0) = u(rng);
    x(i, 1) = 0.001 * u(rng);
    x(i, 2) = u(rng);
    y[i] = 10.0 + std::sin(3.0 * x(i, 0)) + 0.5 * std::pow(x(i, 1) / 0.001, 2) + e(rng);
  }
}

TEST(TrainingTest, IrrelevantInputGetsALongLengthScale) {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  MakeData(150, x, y);
  FitOptions o;
  o.restarts = 2;
  int calls = 0;
  const GpFitResult r = FitGaussianProcess(x, y, o, [&](const FitProgress& p) {
    ++calls;
    EXPECT_EQ(p.restarts, 2);
  });
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(calls, 2);
  const Eigen::VectorXd& l = r.hyperparameters.length_scales;
  // Relative to each input's range (2, 0.002, 2).
  EXPECT_GT(l[2] / 2.0, 10.0 * l[0] / 2.0);
  EXPECT_GT(l[2] / 2.0, 10.0 * l[1] / 0.002);
  EXPECT_LT(l[1], 0.01);  // in raw units: of the order of the 0.001 scale
  EXPECT_NEAR(r.hyperparameters.prior_mean, y.mean(), 1e-12);
  // Noise std recovered roughly (true 0.02).
  EXPECT_NEAR(std::sqrt(r.hyperparameters.noise_variance), 0.02, 0.01);
}

TEST(TrainingTest, NllDropsAndMatchesTheRawHyperparameters) {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  MakeData(100, x, y);
  FitOptions o;
  o.restarts = 1;
  const GpFitResult r = FitGaussianProcess(x, y, o);
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.nll, r.initial_nll - 10.0);
  const NllResult direct = NegativeLogMarginalLikelihood(x, y, r.hyperparameters, false);
  ASSERT_TRUE(direct.ok);
  EXPECT_NEAR(direct.value, r.nll, 1e-6 * std::abs(r.nll) + 1e-6);
}

TEST(TrainingTest, NoiseStaysAboveItsFloorOnNoiselessData) {
  Eigen::MatrixXd x(30, 1);
  Eigen::VectorXd y(30);
  for (int i = 0; i < 30; ++i) {
    x(i, 0) = i / 29.0;
    y[i] = std::sin(4.0 * x(i, 0));
  }
  FitOptions o;
  o.restarts = 1;
  const GpFitResult r = FitGaussianProcess(x, y, o);
  ASSERT_TRUE(r.ok);
  const double y_var = (y.array() - y.mean()).square().mean();
  EXPECT_GE(r.hyperparameters.noise_variance, 0.999e-6 * y_var);
}

TEST(TrainingTest, RockMotionFitGivesAModel) {
  const auto data = testing::MakeSyntheticData(120);
  FitOptions o;
  o.restarts = 1;
  int progress_calls[3] = {0, 0, 0};
  const RockMotionFitResult r =
      FitRockMotionModel(data.inputs, data.outputs, o, [&](int j, const FitProgress&) { ++progress_calls[j]; });
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_TRUE(r.model);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(progress_calls[j], 1);
    EXPECT_LT(r.outputs[j].nll, r.outputs[j].initial_nll);
  }
  // Held-out accuracy: NMSE well below 1 on the translations.
  const auto test = testing::MakeSyntheticData(100, 99);
  BatchPrediction p;
  ASSERT_TRUE(r.model->Predict(test.inputs, false, p).ok);
  for (int j = 0; j < 2; ++j) {
    const double mse = (p.mean.col(j) - test.outputs.col(j)).squaredNorm();
    const double var = (test.outputs.col(j).array() - test.outputs.col(j).mean()).square().sum();
    EXPECT_LT(mse / var, 0.2) << "output " << j;
  }
}

TEST(TrainingTest, RejectsBadArguments) {
  FitOptions o;
  EXPECT_THROW(FitGaussianProcess(Eigen::MatrixXd::Zero(1, 2), Eigen::VectorXd::Zero(1), o), std::invalid_argument);
  o.restarts = 0;
  EXPECT_THROW(FitGaussianProcess(Eigen::MatrixXd::Random(5, 2), Eigen::VectorXd::Zero(5), o), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp

namespace rockex::gp {
namespace {

// A constant input (eval's "mean rock length") must not get a length scale
// made of rounding error: predictions at that same constant stay informative.
TEST(TrainingTest, ConstantInputKeepsAUsableLengthScale) {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
  MakeData(80, x, y);
  x.col(2).setConstant(0.085);
  FitOptions o;
  o.restarts = 1;
  const GpFitResult r = FitGaussianProcess(x, y, o);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.hyperparameters.length_scales[2], 1e-3);
  EXPECT_LT(r.hyperparameters.noise_variance, 0.01);
}

}  // namespace
}  // namespace rockex::gp
