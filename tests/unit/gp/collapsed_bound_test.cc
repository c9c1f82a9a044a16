// Collapsed bound: value against the dense formula, below the exact log
// likelihood, equal to it (to the jitter) at Z = X; gradient in every log
// hyperparameter and every inducing coordinate against central finite
// differences; bad input throws.
#include "gp/collapsed_bound.h"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "gp/inducing_inputs.h"
#include "gp/marginal_likelihood.h"
#include "unit/gp/sparse_test_util.h"

namespace rockex::gp {
namespace {

using testing::DenseBound;
using testing::DenseLogLikelihood;
using testing::HypFor;

TEST(CollapsedBoundTest, ValueMatchesDenseFormula) {
  const auto data = testing::MakeSyntheticData(60);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = data.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    const Eigen::MatrixXd z = ChooseInducingInputs(data.inputs, 15, 3);
    CollapsedBoundEvaluator evaluator(data.inputs, y);
    const BoundResult r = evaluator.Evaluate(h, z, false);
    ASSERT_TRUE(r.ok) << r.error;
    const double expected = DenseBound(data.inputs, y, z, h);
    EXPECT_NEAR(r.value, expected, 1e-9 * std::abs(expected)) << "output " << out;
  }
}

// Titsias' bound is a lower bound for any Z, and tight when Z = X (up to
// the jitter's effect, here sf^2 / sn^2 = 20 times 1e-6 per point).
TEST(CollapsedBoundTest, BelowTheExactLikelihoodAndTightAtTheData) {
  const auto data = testing::MakeSyntheticData(50);
  const Eigen::VectorXd y = data.outputs.col(1);
  const GpHyperparameters h = HypFor(y);
  const double exact = DenseLogLikelihood(data.inputs, y, h);
  CollapsedBoundEvaluator evaluator(data.inputs, y);
  for (int m : {5, 20, 40}) {
    const BoundResult r = evaluator.Evaluate(h, ChooseInducingInputs(data.inputs, m, 11), false);
    ASSERT_TRUE(r.ok);
    EXPECT_LT(r.value, exact) << "M = " << m;
  }
  const BoundResult at_data = evaluator.Evaluate(h, data.inputs, false);
  ASSERT_TRUE(at_data.ok);
  EXPECT_LE(at_data.value, exact + 1e-9 * std::abs(exact));
  EXPECT_NEAR(at_data.value, exact, 50 * 20 * 1e-6 * 10);
}

// Central differences: step 1e-5 in each log hyperparameter and 1e-5 length
// scales in each inducing coordinate; M = 70 > 64, so the blocked
// triangular inverse recurses.
TEST(CollapsedBoundTest, GradientMatchesFiniteDifferences) {
  const auto data = testing::MakeSyntheticData(160);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = data.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    // Inducing inputs off the data (perturbed rows), so that no gradient vanishes by symmetry.
    Eigen::MatrixXd z = ChooseInducingInputs(data.inputs, 70, 5 + out);
    std::mt19937_64 rng(17);
    std::normal_distribution<double> jiggle(0.0, 0.2);
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      for (int d = 0; d < 8; ++d) z(i, d) += jiggle(rng) * h.length_scales[d];
    }
    CollapsedBoundEvaluator evaluator(data.inputs, y);
    const BoundResult base = evaluator.Evaluate(h, z, true);
    ASSERT_TRUE(base.ok) << base.error;
    ASSERT_EQ(base.hyperparameter_gradient.size(), 10);
    ASSERT_EQ(base.inducing_gradient.rows(), 70);
    ASSERT_EQ(base.inducing_gradient.cols(), 8);
    const Eigen::VectorXd theta = ToLogHyperparameters(h);
    for (int k = 0; k < 10; ++k) {
      const double step = 1e-5;
      Eigen::VectorXd tp = theta, tm = theta;
      tp[k] += step;
      tm[k] -= step;
      const double fp = evaluator.Evaluate(FromLogHyperparameters(tp, h.prior_mean), z, false).value;
      const double fm = evaluator.Evaluate(FromLogHyperparameters(tm, h.prior_mean), z, false).value;
      const double fd = (fp - fm) / (2.0 * step);
      EXPECT_NEAR(base.hyperparameter_gradient[k], fd, 1e-5 * std::max(1.0, std::abs(fd)))
          << "output " << out << " parameter " << k;
    }
    for (Eigen::Index i = 0; i < z.rows(); ++i) {
      for (int d = 0; d < 8; ++d) {
        const double step = 1e-5 * h.length_scales[d];
        Eigen::MatrixXd zp = z, zm = z;
        zp(i, d) += step;
        zm(i, d) -= step;
        const double fd = (evaluator.Evaluate(h, zp, false).value - evaluator.Evaluate(h, zm, false).value) / (2.0 * step);
        // Compared as a derivative per length scale, the unit in which the bound varies.
        EXPECT_NEAR(base.inducing_gradient(i, d) * h.length_scales[d], fd * h.length_scales[d],
                    1e-5 * std::max(1.0, std::abs(fd * h.length_scales[d])))
            << "output " << out << " inducing " << i << " input " << d;
      }
    }
  }
}

TEST(CollapsedBoundTest, BadInputThrows) {
  const auto data = testing::MakeSyntheticData(20);
  const Eigen::VectorXd y = data.outputs.col(0);
  const GpHyperparameters h = HypFor(y);
  EXPECT_THROW(CollapsedBoundEvaluator(data.inputs, y.head(19)), std::invalid_argument);
  Eigen::MatrixXd x_nan = data.inputs;
  x_nan(3, 2) = std::nan("");
  EXPECT_THROW(CollapsedBoundEvaluator(x_nan, y), std::invalid_argument);
  CollapsedBoundEvaluator evaluator(data.inputs, y);
  EXPECT_THROW(evaluator.Evaluate(h, Eigen::MatrixXd::Zero(4, 7), false), std::invalid_argument);
  EXPECT_THROW(evaluator.Evaluate(h, Eigen::MatrixXd::Zero(0, 8), false), std::invalid_argument);
  Eigen::MatrixXd z = data.inputs.topRows(4);
  z(1, 1) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(evaluator.Evaluate(h, z, false), std::invalid_argument);
  GpHyperparameters bad = h;
  bad.noise_variance = -1.0;
  EXPECT_THROW(evaluator.Evaluate(bad, data.inputs.topRows(4), false), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
