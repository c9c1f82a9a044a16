// Tests for the capture cost (eq. 21-22) and its command gradient.
#include "control/cost.h"

#include <gtest/gtest.h>

#include "unit/control/analytic_predictors.h"

namespace rockex::control {
namespace {

// Worked value: x_rb = 0.1, z_rb = -0.05, E = (-0.02, 0.01), Var = (1e-4, 4e-4):
// J = 1e-4 + 4e-4 + 0.08^2 + 0.04^2 = 0.0085.
TEST(CaptureCost, WorkedValue) {
  EXPECT_NEAR(CaptureCost(0.1, -0.05, {-0.02, 0.01, 0.3}, {1e-4, 4e-4, 9.0}), 0.0085, 1e-15);
}

TEST(CaptureCost, InputIsStateThenCommand) {
  const GpInput xi = BuildGpInput(RockState(1, 2, 3, 4, 5), Command(6, 7, 8));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(xi(i), i + 1.0);
}

// dJ/du (in `metric`) from the model's input gradients against central
// differences of J, at one state and command.
void ExpectGradientMatchesFiniteDifferences(gp::BatchPredictor& model, const CaptureMetric& metric) {
  const RockState x(0.07, -0.03, 0.1, 0.2, 0.15);
  const Command u(0.4, 0.012, 0.01);
  gp::BatchPrediction p;
  ASSERT_TRUE(model.Predict(BuildGpInput(x, u), true, p).ok);
  const Eigen::Vector3d g = CaptureCostGradient(x(0), x(1), p.mean.row(0).transpose(), p.mean_gradient.row(0),
                                                p.variance_gradient.row(0), metric);
  for (int k = 0; k < 3; ++k) {
    const double h = 1e-6;
    Command up = u, um = u;
    up(k) += h;
    um(k) -= h;
    gp::BatchPrediction a, b;
    ASSERT_TRUE(model.Predict(BuildGpInput(x, up), false, a).ok);
    ASSERT_TRUE(model.Predict(BuildGpInput(x, um), false, b).ok);
    const double fd = (CaptureCost(x(0), x(1), a.mean.row(0).transpose(), a.variance.row(0).transpose(), metric) -
                       CaptureCost(x(0), x(1), b.mean.row(0).transpose(), b.variance.row(0).transpose(), metric)) /
                      (2 * h);
    EXPECT_NEAR(g(k), fd, 1e-7 * std::max(1.0, std::abs(fd))) << "k = " << k << ", z weight " << metric.z_weight;
  }
}

TEST(CaptureCost, GradientMatchesFiniteDifferences) {
  testing::StillRockPredictor still(3e-6);
  testing::DoubleWellPredictor well;
  ExpectGradientMatchesFiniteDifferences(still, {});
  ExpectGradientMatchesFiniteDifferences(well, {});
}

// The weighted metric (CaptureMetric): worked value with w = 4, the same
// J as w = 1 on a move with no z part, and gradients by central differences.
// J_4 = 1e-4 + 4 * 4e-4 + 0.08^2 + 4 * 0.04^2 = 0.0145.
TEST(CaptureCost, WeightedMetricWorkedValueAndDistance) {
  const CaptureMetric w4{4.0};
  EXPECT_NEAR(CaptureCost(0.1, -0.05, {-0.02, 0.01, 0.3}, {1e-4, 4e-4, 9.0}, w4), 0.0145, 1e-15);
  EXPECT_EQ(CaptureCost(0.1, -0.05, {-0.02, 0.01, 0.3}, {1e-4, 4e-4, 9.0}, CaptureMetric{}),
            CaptureCost(0.1, -0.05, {-0.02, 0.01, 0.3}, {1e-4, 4e-4, 9.0}));
  EXPECT_NEAR(CaptureCost(0.1, 0.0, {-0.02, 0.0, 0.0}, {1e-4, 0.0, 0.0}, w4), 1e-4 + 0.08 * 0.08, 1e-15);
  EXPECT_NEAR(CaptureDistance(0.03, 0.02, w4), 0.05, 1e-15);
  EXPECT_NEAR(CaptureDistance(0.03, 0.04, CaptureMetric{}), 0.05, 1e-15);
}

TEST(CaptureCost, WeightedGradientMatchesFiniteDifferences) {
  testing::StillRockPredictor still(3e-6);  // its dz depends on the command
  testing::DoubleWellPredictor well;
  ExpectGradientMatchesFiniteDifferences(still, {3.0});
  ExpectGradientMatchesFiniteDifferences(well, {3.0});
  // The weight is really used.
  const RockState x(0.07, -0.03, 0.1, 0.2, 0.15);
  gp::BatchPrediction p;
  ASSERT_TRUE(still.Predict(BuildGpInput(x, Command(0.4, 0.012, 0.01)), true, p).ok);
  const Eigen::Vector3d g3 = CaptureCostGradient(x(0), x(1), p.mean.row(0).transpose(), p.mean_gradient.row(0),
                                                 p.variance_gradient.row(0), {3.0});
  const Eigen::Vector3d g1 = CaptureCostGradient(x(0), x(1), p.mean.row(0).transpose(), p.mean_gradient.row(0),
                                                 p.variance_gradient.row(0));
  EXPECT_GT((g3 - g1).norm(), 1e-3 * g1.norm());
}

}  // namespace
}  // namespace rockex::control
