// NLL (eq. 11): value against a dense computation, gradient against central
// finite differences in every log hyperparameter (8 length scales, both variances);
// the reusable NllEvaluator against one-shot calls.
#include "gp/marginal_likelihood.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

GpHyperparameters Hyp() {
  GpHyperparameters h;
  h.signal_variance = 1.5e-4;
  h.noise_variance = 2e-6;
  h.length_scales.resize(8);
  h.length_scales << 0.08, 0.05, 0.6, 1.2, 0.04, 1.3, 0.01, 0.2;
  h.prior_mean = 0.004;
  return h;
}

TEST(MarginalLikelihoodTest, ValueMatchesDenseFormula) {
  const auto data = testing::MakeSyntheticData(40);
  const Eigen::VectorXd y = data.outputs.col(0);
  const GpHyperparameters h = Hyp();
  Eigen::MatrixXd k = KernelMatrix(data.inputs, data.inputs, h);
  k.diagonal().array() += h.noise_variance;
  const Eigen::VectorXd r = y.array() - h.prior_mean;
  const double expected = 0.5 * r.dot(k.inverse() * r) + 0.5 * std::log(k.determinant()) +
                          20.0 * std::log(2.0 * std::numbers::pi);
  const NllResult nll = NegativeLogMarginalLikelihood(data.inputs, y, h, false);
  ASSERT_TRUE(nll.ok) << nll.error;
  EXPECT_NEAR(nll.value, expected, 1e-8 * std::abs(expected));
}

TEST(MarginalLikelihoodTest, GradientMatchesFiniteDifferences) {
  const auto data = testing::MakeSyntheticData(130);  // > 64: the blocked inverse recurses
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = data.outputs.col(out);
    GpHyperparameters h = Hyp();
    h.signal_variance = (y.array() - y.mean()).square().mean();
    h.noise_variance = 0.05 * h.signal_variance;
    const NllResult base = NegativeLogMarginalLikelihood(data.inputs, y, h, true);
    ASSERT_TRUE(base.ok);
    ASSERT_EQ(base.gradient.size(), 10);
    const Eigen::VectorXd theta = ToLogHyperparameters(h);
    for (int k = 0; k < 10; ++k) {
      const double step = 1e-5;
      Eigen::VectorXd tp = theta, tm = theta;
      tp[k] += step;
      tm[k] -= step;
      const double fp = NegativeLogMarginalLikelihood(data.inputs, y, FromLogHyperparameters(tp, h.prior_mean), false).value;
      const double fm = NegativeLogMarginalLikelihood(data.inputs, y, FromLogHyperparameters(tm, h.prior_mean), false).value;
      const double fd = (fp - fm) / (2.0 * step);
      EXPECT_NEAR(base.gradient[k], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "output " << out << " parameter " << k;
    }
  }
}

// The reused workspace gives what a fresh one-shot call gives, in any order
// of hyperparameters, including after an evaluation whose factorisation
// needed jitter (length scales so long that K is sf^2 times the all-ones
// matrix, rank 1, and a noise variance below sf^2's rounding).
TEST(MarginalLikelihoodTest, ReusedEvaluatorEqualsOneShotCalls) {
  const auto data = testing::MakeSyntheticData(150);  // > 2 x 64: two levels of the blocked inverse
  const Eigen::VectorXd y = data.outputs.col(1);
  NllEvaluator evaluator(data.inputs, y);
  EXPECT_EQ(evaluator.training_size(), 150);
  EXPECT_EQ(evaluator.input_dim(), 8);
  GpHyperparameters singular = Hyp();
  singular.length_scales *= 1e9;  // exp(-r^2/2) rounds to 1 for every pair
  singular.noise_variance = 1e-30;
  for (int pass = 0; pass < 2; ++pass) {
    for (double scale : {1.0, 0.3, 4.0, -1.0, 1.0}) {
      const GpHyperparameters h = scale < 0 ? singular : [&] {
        GpHyperparameters g = Hyp();
        g.length_scales *= scale;
        g.signal_variance *= scale;
        return g;
      }();
      for (bool want_gradient : {true, false}) {
        const NllResult reused = evaluator.Evaluate(h, want_gradient);
        const NllResult fresh = NegativeLogMarginalLikelihood(data.inputs, y, h, want_gradient);
        ASSERT_EQ(reused.ok, fresh.ok) << "scale " << scale;
        ASSERT_TRUE(fresh.ok) << fresh.error;
        EXPECT_EQ(reused.jitter, fresh.jitter) << "scale " << scale;
        if (scale < 0) {
          EXPECT_GT(fresh.jitter, 0.0);
        }
        EXPECT_NEAR(reused.value, fresh.value, 1e-12 * std::abs(fresh.value)) << "scale " << scale;
        ASSERT_EQ(reused.gradient.size(), want_gradient ? 10 : 0);
        for (Eigen::Index k = 0; k < reused.gradient.size(); ++k) {
          EXPECT_NEAR(reused.gradient[k], fresh.gradient[k], 1e-12 * std::max(1.0, std::abs(fresh.gradient[k])))
              << "scale " << scale << " parameter " << k;
        }
      }
    }
  }
}

TEST(MarginalLikelihoodTest, EvaluatorRejectsBadSizesAndHyperparameters) {
  const auto data = testing::MakeSyntheticData(10);
  EXPECT_THROW(NllEvaluator(data.inputs, Eigen::VectorXd::Zero(9)), std::invalid_argument);
  EXPECT_THROW(NllEvaluator(Eigen::MatrixXd(0, 8), Eigen::VectorXd(0)), std::invalid_argument);
  NllEvaluator evaluator(data.inputs, data.outputs.col(0));
  GpHyperparameters h = Hyp();
  h.noise_variance = -1.0;
  EXPECT_THROW(evaluator.Evaluate(h, true), std::invalid_argument);
  h = Hyp();
  h.length_scales.resize(3);
  EXPECT_THROW(evaluator.Evaluate(h, false), std::invalid_argument);
}

TEST(MarginalLikelihoodTest, LogParameterRoundTrip) {
  const GpHyperparameters h = Hyp();
  const GpHyperparameters back = FromLogHyperparameters(ToLogHyperparameters(h), h.prior_mean);
  EXPECT_NEAR(back.signal_variance, h.signal_variance, 1e-18);
  EXPECT_NEAR(back.noise_variance, h.noise_variance, 1e-20);
  EXPECT_TRUE(back.length_scales.isApprox(h.length_scales, 1e-14));
}

}  // namespace
}  // namespace rockex::gp
