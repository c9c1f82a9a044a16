// Tests for the scaled sigma points and weights.
#include "ukf/sigma_points.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace rockex::ukf {
namespace {

// Worked values: n = 2, alpha = 0.8, beta = 2, kappa = 1 -> lambda = 0.64*3 - 2 = -0.08.
TEST(SigmaWeights, MatchHandComputedValues) {
  const SigmaWeights w = MakeSigmaWeights(2, {0.8, 2.0, 1.0});
  ASSERT_EQ(w.mean.size(), 5);
  EXPECT_NEAR(w.mean(0), -0.08 / 1.92, 1e-15);
  EXPECT_NEAR(w.covariance(0), -0.08 / 1.92 + (1.0 - 0.64 + 2.0), 1e-15);
  for (int i = 1; i < 5; ++i) {
    EXPECT_NEAR(w.mean(i), 1.0 / 3.84, 1e-15);
    EXPECT_NEAR(w.covariance(i), 1.0 / 3.84, 1e-15);
  }
  EXPECT_NEAR(w.mean.sum(), 1.0, 1e-14);
  EXPECT_NEAR(w.gamma, std::sqrt(1.92), 1e-15);
}

// The points reproduce the mean and covariance exactly (the UT's defining property).
TEST(SigmaPoints, ReproduceMeanAndCovariance) {
  Eigen::VectorXd x(3);
  x << 1.0, -2.0, 0.5;
  Eigen::MatrixXd p(3, 3);
  p << 2.0, 0.3, -0.1, 0.3, 1.0, 0.2, -0.1, 0.2, 0.5;
  for (double alpha : {1e-3, 0.3, 1.0}) {
    const SigmaWeights w = MakeSigmaWeights(3, {alpha, 2.0, 0.0});
    Eigen::MatrixXd pts;
    ASSERT_TRUE(GenerateSigmaPoints(x, p, w, pts).ok());
    const Eigen::VectorXd m = pts * w.mean;
    const Eigen::MatrixXd d = pts.colwise() - x;
    const Eigen::MatrixXd c = d * w.covariance.asDiagonal() * d.transpose();
    EXPECT_LT((m - x).norm(), 1e-9) << alpha;
    EXPECT_LT((c - p).norm(), 1e-9) << alpha;
  }
}

TEST(SigmaWeights, RejectsOutOfRangeParameters) {
  EXPECT_THROW(MakeSigmaWeights(0, {}), std::invalid_argument);
  EXPECT_THROW(MakeSigmaWeights(3, {0.0, 2.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(MakeSigmaWeights(3, {1.5, 2.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(MakeSigmaWeights(3, {0.5, 2.0, -3.0}), std::invalid_argument);
  EXPECT_NO_THROW(MakeSigmaWeights(2, {1.0, 2.0, 3.0 - 2.0}));
}

TEST(SigmaPoints, NonPositiveDefiniteCovarianceIsAStatus) {
  const SigmaWeights w = MakeSigmaWeights(2, {});
  Eigen::MatrixXd pts;
  const FilterStatus st = GenerateSigmaPoints(Eigen::Vector2d(0, 0), Eigen::Vector2d(1.0, -1.0).asDiagonal().toDenseMatrix(), w, pts);
  EXPECT_EQ(st.code, FilterError::kCholeskyFailed);
  EXPECT_FALSE(st.error.empty());
}

}  // namespace
}  // namespace rockex::ukf
