// util::WrapAngle, the project's one angle wrap: (-pi, pi] exactly at both
// ends, identity inside, periodic outside; and the UKF and the rig features
// use that same function (their old copies wrapped -pi to different ends).
#include "util/angle.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "rig/features.h"
#include "ukf/angles.h"

namespace rockex::util {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(WrapAngle, RangeIsMinusPiExcludedToPiIncluded) {
  EXPECT_EQ(WrapAngle(kPi), kPi);
  EXPECT_EQ(WrapAngle(-kPi), kPi);
  EXPECT_EQ(WrapAngle(0.5), 0.5);
  EXPECT_EQ(WrapAngle(-0.5), -0.5);
  EXPECT_NEAR(WrapAngle(2 * kPi + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(-2 * kPi - 0.5), -0.5, 1e-15);
  EXPECT_NEAR(WrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(7.0), 7.0 - 2 * kPi, 1e-15);
  for (double a = -20.0; a <= 20.0; a += 0.0137) {
    const double w = WrapAngle(a);
    EXPECT_GT(w, -kPi) << a;
    EXPECT_LE(w, kPi) << a;
    EXPECT_NEAR(std::remainder(w - a, 2 * kPi), 0.0, 1e-12) << a;
  }
  EXPECT_TRUE(std::isnan(WrapAngle(std::numeric_limits<double>::quiet_NaN())));
}

TEST(WrapAngle, TheFilterAndTheFeaturesWrapAlike) {
  // A rock lying at exactly -pi: the training features and the filter's
  // measurement must see the same angle (before, the UKF gave -pi).
  EXPECT_EQ(ukf::WrapAngle(-kPi), rig::WrapAngle(-kPi));
  EXPECT_EQ(ukf::WrapAngle(-kPi), kPi);
  for (double a = -10.0; a <= 10.0; a += 0.31) EXPECT_EQ(ukf::WrapAngle(a), rig::WrapAngle(a)) << a;
}

}  // namespace
}  // namespace rockex::util
