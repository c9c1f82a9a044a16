// Planar pose in the rig's world frame (x forward = digging direction, z up),
// SI units, and the few frame operations the simulator needs.
#pragma once

#include <array>
#include <cmath>

namespace rockex::sim {

// A point in the x-z plane, metres: {x_m, z_m}.
using Point2 = std::array<double, 2>;

// theta_rad is measured counter-clockwise in the x-z plane drawn with x to the
// right and z up (a rotation from +x toward +z). It is not wrapped: the
// bucket's angle is continuous across steps.
struct Pose2 {
  double x_m = 0.0;
  double z_m = 0.0;
  double theta_rad = 0.0;
};

// World coordinates of `local`, a point given in the frame of `pose`.
inline Point2 ToWorld(const Pose2& pose, const Point2& local) {
  const double c = std::cos(pose.theta_rad);
  const double s = std::sin(pose.theta_rad);
  return {pose.x_m + c * local[0] - s * local[1], pose.z_m + s * local[0] + c * local[1]};
}

}  // namespace rockex::sim
