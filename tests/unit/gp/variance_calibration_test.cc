// The local variance calibration (gaussian_process.h): a GP fitted to data
// whose noise is 10x larger in one half of the input space gets a larger
// predictive variance there and a smaller one in the quiet half, and its
// held-out standardised residuals come out near 1 in both halves; the
// calibrated variance's input gradient equals finite differences; the
// scores are the textbook leave-one-out residuals; bad calibrations throw.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>

#include "gp/gaussian_process.h"
#include "gp/training.h"

namespace rockex::gp {
namespace {

// y = sin(2 x0) + x1 with noise sd 0.02 for x0 < 0 and 0.2 for x0 >= 0.
struct Data {
  Eigen::MatrixXd x;
  Eigen::VectorXd y;
};
Data Make(int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> g;
  Data d{Eigen::MatrixXd(n, 2), Eigen::VectorXd(n)};
  for (int i = 0; i < n; ++i) {
    d.x(i, 0) = uni(rng);
    d.x(i, 1) = uni(rng);
    d.y[i] = std::sin(2.0 * d.x(i, 0)) + d.x(i, 1) + (d.x(i, 0) < 0.0 ? 0.02 : 0.2) * g(rng);
  }
  return d;
}

GaussianProcess Fit(const Data& d) {
  FitOptions o;
  o.restarts = 2;
  const GpFitResult fit = FitGaussianProcess(d.x, d.y, o);
  EXPECT_TRUE(fit.ok) << fit.error;
  std::string error;
  auto gp = GaussianProcess::Create(d.x, d.y, fit.hyperparameters, &error);
  EXPECT_TRUE(gp.has_value()) << error;
  return *gp;
}

// Mean squared standardised residual on the quiet (x0 < 0) and noisy halves.
std::pair<double, double> HalfScores(const GaussianProcess& gp, const Data& test) {
  GpPrediction p;
  gp.Predict(test.x, false, p);
  double sum[2] = {0, 0};
  int count[2] = {0, 0};
  for (Eigen::Index i = 0; i < test.x.rows(); ++i) {
    const int half = test.x(i, 0) < 0.0 ? 0 : 1;
    sum[half] += (test.y[i] - p.mean[i]) * (test.y[i] - p.mean[i]) / p.variance[i];
    ++count[half];
  }
  return {sum[0] / count[0], sum[1] / count[1]};
}

TEST(VarianceCalibrationTest, HeteroscedasticNoiseIsFoundAndCalibrated) {
  const Data train = Make(400, 1), test = Make(2000, 2);
  GaussianProcess gp = Fit(train);
  const auto [quiet_before, noisy_before] = HalfScores(gp, test);
  // A constant noise variance sits between the two: too large for the quiet
  // half, too small for the noisy one.
  EXPECT_LT(quiet_before, 0.5);
  EXPECT_GT(noisy_before, 1.5);

  const VarianceCalibrationFit fit = gp.FitVarianceCalibration();
  EXPECT_GT(fit.loo_log_likelihood, fit.uncalibrated_log_likelihood + 50.0);
  gp.SetVarianceCalibration(fit.calibration);
  const auto [quiet_after, noisy_after] = HalfScores(gp, test);
  // Near 1 in both halves (measured: quiet 0.04 -> 0.60, the local mean
  // mixing in some of the noisy half near x0 = 0), and a third of the
  // log-distance from 1 or less.
  EXPECT_GT(quiet_after, 0.4);
  EXPECT_LT(quiet_after, 2.0);
  EXPECT_GT(noisy_after, 0.5);
  EXPECT_LT(noisy_after, 2.0);
  EXPECT_LT(std::abs(std::log(quiet_after)), std::abs(std::log(quiet_before)) / 3.0);
  EXPECT_LT(std::abs(std::log(noisy_after)), std::abs(std::log(noisy_before)));

  // The mean is unchanged; the variance scales by r(x).
  GaussianProcess plain = Fit(train);
  GpPrediction a, b;
  gp.Predict(test.x.topRows(5), false, a);
  plain.Predict(test.x.topRows(5), false, b);
  EXPECT_EQ(a.mean, b.mean);
  EXPECT_NE(a.variance, b.variance);
}

TEST(VarianceCalibrationTest, ScoresAreTheLeaveOneOutResiduals) {
  const Data train = Make(40, 3);
  const GaussianProcess gp = Fit(train);
  const VarianceCalibrationFit fit = gp.FitVarianceCalibration();
  ASSERT_EQ(fit.calibration.scores.size(), 40);
  // Refit without point i, with the same hyperparameters, by brute force.
  for (int i : {0, 17, 39}) {
    Data rest{Eigen::MatrixXd(39, 2), Eigen::VectorXd(39)};
    for (int k = 0, r = 0; k < 40; ++k) {
      if (k == i) continue;
      rest.x.row(r) = train.x.row(k);
      rest.y[r++] = train.y[k];
    }
    std::string error;
    const auto loo = GaussianProcess::Create(rest.x, rest.y, gp.hyperparameters(), &error);
    ASSERT_TRUE(loo.has_value());
    GpPrediction p;
    loo->Predict(train.x.row(i), false, p);
    const double z2 = (train.y[i] - p.mean[0]) * (train.y[i] - p.mean[0]) / p.variance[0];
    EXPECT_NEAR(fit.calibration.scores[i], z2, 1e-6 * (1.0 + z2)) << i;
  }
}

TEST(VarianceCalibrationTest, CalibratedVarianceGradientMatchesFiniteDifferences) {
  const Data train = Make(120, 4);
  GaussianProcess gp = Fit(train);
  gp.SetVarianceCalibration(gp.FitVarianceCalibration().calibration);
  const Data q = Make(6, 5);
  GpPrediction p;
  gp.Predict(q.x, true, p);
  for (int d = 0; d < 2; ++d) {
    const double step = 1e-6;
    Eigen::MatrixXd xp = q.x, xm = q.x;
    xp.col(d).array() += step;
    xm.col(d).array() -= step;
    GpPrediction pp, pm;
    gp.Predict(xp, true, pp);  // the gradient path, so that the variances compared come from one path
    gp.Predict(xm, true, pm);
    for (int i = 0; i < 6; ++i) {
      const double fd = (pp.variance[i] - pm.variance[i]) / (2 * step);
      EXPECT_NEAR(p.variance_gradient(i, d), fd, 1e-5 * (std::abs(fd) + p.variance[i])) << i << "," << d;
    }
  }
  // Both prediction paths agree on the calibrated variance.
  GpPrediction small;
  gp.Predict(q.x, false, small);
  EXPECT_LE((small.variance - p.variance).cwiseAbs().maxCoeff(), 1e-12 * p.variance.maxCoeff());
}

TEST(VarianceCalibrationTest, BadCalibrationsThrow) {
  GaussianProcess gp = Fit(Make(30, 6));
  VarianceCalibration c;
  c.scores = Eigen::VectorXd::Ones(29);
  EXPECT_THROW(gp.SetVarianceCalibration(c), std::invalid_argument);
  c.scores = Eigen::VectorXd::Ones(30);
  c.scores[3] = -1.0;
  EXPECT_THROW(gp.SetVarianceCalibration(c), std::invalid_argument);
  c.scores[3] = std::nan("");
  EXPECT_THROW(gp.SetVarianceCalibration(c), std::invalid_argument);
  c.scores[3] = 1.0;
  c.prior_weight = 0.0;
  EXPECT_THROW(gp.SetVarianceCalibration(c), std::invalid_argument);
  EXPECT_FALSE(gp.variance_calibration().enabled());
}

}  // namespace
}  // namespace rockex::gp
