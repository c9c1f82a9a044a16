// NMSE (eq. 23) and NLPD (eq. 24) against hand-worked values.
#include "gp/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rockex::gp {
namespace {

TEST(MetricsTest, NmseWorkedValue) {
  const Eigen::Vector3d y(1.0, 2.0, 3.0), mean(1.5, 2.0, 2.0);
  // numerator 0.25 + 0 + 1 = 1.25; denominator with ybar = 1: 0 + 1 + 4 = 5
  EXPECT_NEAR(NormalisedMeanSquaredError(y, mean, 1.0), 0.25, 1e-15);
  EXPECT_NEAR(NormalisedMeanSquaredError(y, Eigen::Vector3d::Constant(2.0), 2.0), 1.0, 1e-15);
  EXPECT_THROW(NormalisedMeanSquaredError(Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1), 1.0), std::invalid_argument);
}

TEST(MetricsTest, NlpdWorkedValue) {
  const Eigen::Vector2d y(0.0, 1.0), mean(0.0, 0.0), var(1.0, 4.0);
  const double expected = 0.5 * (0.5 * std::log(2 * std::numbers::pi) + 0.5 * std::log(8 * std::numbers::pi) + 0.125);
  EXPECT_NEAR(NegativeLogPredictiveDensity(y, mean, var), expected, 1e-14);
  EXPECT_THROW(NegativeLogPredictiveDensity(y, mean, Eigen::Vector2d(1.0, 0.0)), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
