// Model quantities: eq. 7 and its inverse, xi assembly, angle wrapping.
#include "rig/features.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace rockex::rig {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(FeaturesTest, ActionIsDirectionAndLength) {
  const BucketAction a = ToAction({0.003, 0.004, -0.02});
  EXPECT_NEAR(a.dL_b_m, 0.005, 1e-15);
  EXPECT_NEAR(a.phi_rad, std::atan2(0.004, 0.003), 1e-15);
  EXPECT_EQ(a.dtheta_b_rad, -0.02);
  EXPECT_NEAR(ToAction({-0.01, 0.0, 0.0}).phi_rad, kPi, 1e-15);  // backwards: +pi, not -pi
  EXPECT_NEAR(ToAction({0.0, -0.01, 0.0}).phi_rad, -kPi / 2, 1e-15);
  EXPECT_EQ(ToAction({0.0, 0.0, 0.1}).phi_rad, 0.0);
}

TEST(FeaturesTest, MotionRoundTrip) {
  for (const BucketMotion m : {BucketMotion{0.01, -0.005, 0.1}, BucketMotion{-0.002, 0.015, -0.3}}) {
    const BucketMotion back = ToMotion(ToAction(m));
    EXPECT_NEAR(back.dx_b_m, m.dx_b_m, 1e-15);
    EXPECT_NEAR(back.dz_b_m, m.dz_b_m, 1e-15);
    EXPECT_EQ(back.dtheta_b_rad, m.dtheta_b_rad);
  }
  EXPECT_THROW(ToMotion({0.0, -0.01, 0.0}), std::invalid_argument);
}

TEST(FeaturesTest, InputLayout) {
  StateVector x;
  x << -0.1, 0.02, 0.3, 0.7, 0.09;
  const InputVector xi = BuildInput(x, {0.5, 0.015, -0.05});
  Eigen::Matrix<double, 8, 1> expected;
  expected << -0.1, 0.02, 0.3, 0.7, 0.09, 0.5, 0.015, -0.05;
  EXPECT_EQ(xi, expected);
  EXPECT_EQ(StateOf(xi), x);
  EXPECT_EQ(ActionOf(xi).dL_b_m, 0.015);
  EXPECT_EQ(xi[kLambdaR], 0.09);
}

TEST(FeaturesTest, WrapAngle) {
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(2 * kPi + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * kPi - 0.5), -0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(7.0), 7.0 - 2 * kPi, 1e-15);
}

}  // namespace
}  // namespace rockex::rig
