// The one angle wrap of rockex: training features, the datasets, the
// GP-UKF's residuals and means, and the estimator's measurements all use
// it, so a rock at theta = -pi is the same input to the model everywhere.
// Header-only (no link dependency): the maths libraries use it too.
#pragma once

#include <cmath>
#include <numbers>

namespace rockex::util {

// angle_rad wrapped to (-pi, pi] (the convention of ROS angles::normalize_angle):
// WrapAngle(pi) == pi, WrapAngle(-pi) == pi. Exact for |angle| <= pi;
// std::remainder otherwise. NaN stays NaN; +-inf gives NaN.
inline double WrapAngle(double angle_rad) {
  constexpr double kPi = std::numbers::pi;
  if (angle_rad > -kPi && angle_rad <= kPi) return angle_rad;
  double a = std::remainder(angle_rad, 2.0 * kPi);  // in [-pi, pi]
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

}  // namespace rockex::util
