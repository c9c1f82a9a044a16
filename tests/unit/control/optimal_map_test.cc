// Tests for the Fig. 7 map helper.
#include "control/optimal_map.h"

#include <gtest/gtest.h>

#include <cmath>

#include "unit/control/analytic_predictors.h"

namespace rockex::control {
namespace {

// Rock that stays put: every cell farther than dL_max gets dL = dL_max and phi = atan2(z, x).
TEST(OptimalMap, StillRockPointsAtTheRockWithFullStep) {
  testing::StillRockPredictor model;
  CaptureOptimizer opt(model, {});
  const std::vector<double> xs = {0.04, 0.08, 0.12}, zs = {-0.06, 0.0, 0.05};
  const OptimalMap map = ComputeOptimalMap(opt, xs, zs, 0.0, 0.0, 0.15);
  ASSERT_EQ(map.phi_rad.rows(), 3);
  ASSERT_EQ(map.phi_rad.cols(), 3);
  EXPECT_EQ(map.failures, 0);
  EXPECT_LE(map.predict_calls, 9 * 5);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(map.dl_m(i, j), 0.02, 1e-6);
      EXPECT_NEAR(map.phi_rad(i, j), std::atan2(zs[i], xs[j]), 1e-4);
    }
  }
}

TEST(OptimalMap, FailuresAreNaN) {
  testing::StillRockPredictor model;
  model.fail = true;
  CaptureOptimizer opt(model, {});
  const OptimalMap map = ComputeOptimalMap(opt, {0.1, 0.2}, {0.0}, 0.0, 0.0, 0.15);
  EXPECT_EQ(map.failures, 2);
  EXPECT_TRUE(std::isnan(map.phi_rad(0, 1)));
  EXPECT_THROW(ComputeOptimalMap(opt, {}, {0.0}, 0.0, 0.0, 0.15), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::control
