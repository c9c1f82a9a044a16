// What `rockex collect` commands (paper Sec. V.B): the approach target just
// behind the rock with a random x offset, then random bucket increments
// u_b = [dx_b, dz_b, dtheta_b], each component uniform within limits, kept
// inside a workspace box for the capture point. No DDS; seeded, so a
// collection is reproducible.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace rockex::cli {

// Per-step limits: dx_b in [dx_min_m, dx_max_m], dz_b in [-dz_max_m,
// dz_max_m], dtheta_b in [-dtheta_max_rad, dtheta_max_rad]. Defaults keep
// dL_b = hypot(dx, dz) <= 0.022 m (the paper's controller uses dL_max =
// 0.02 m) and move the bucket forward into the rock (dx >= 0).
struct StepLimits {
  double dx_min_m = 0.0;
  double dx_max_m = 0.02;
  double dz_max_m = 0.01;
  double dtheta_max_rad = 0.05;
};

// Capture-point box the increments keep to (world frame, SI).
struct CaptureBox {
  double x_min_m = -1e9, x_max_m = 1e9;
  double z_min_m = -1e9, z_max_m = 1e9;
  double theta_min_rad = -0.35, theta_max_rad = 0.35;
};

struct BucketPose {
  double x_m = 0.0, z_m = 0.0, theta_rad = 0.0;
};

struct Increment {
  double dx_m = 0.0, dz_m = 0.0, dtheta_rad = 0.0;
};

// Distance from the capture point forward to the cutting-edge tip of the
// default bucket (sim/bucket.h: E = (0.160, -0.046) in the bucket frame).
inline constexpr double kCaptureToEdgeM = 0.160;

class CollectPlan {
 public:
  // Throws std::invalid_argument when a limit is negative or not finite,
  // dx_min > dx_max, or the offset range is reversed.
  CollectPlan(StepLimits limits, CaptureBox box, double offset_min_m, double offset_max_m, uint64_t seed);

  // Approach target: the cutting edge `offset` (uniform in [offset_min,
  // offset_max]) behind the rock's rear (rock_x - rock_length / 2), at height
  // z_m and theta 0: x = rock_x - rock_length/2 - kCaptureToEdgeM - offset.
  BucketPose ApproachTarget(double rock_x_m, double rock_length_m, double z_m);

  // A random increment from `pose`: each component uniform in its limits; a
  // component that would leave the box is mirrored (-d), and clamped to the
  // box edge if the mirror leaves it too (dx is clamped to >= 0 space left).
  Increment NextIncrement(const BucketPose& pose);

  const StepLimits& limits() const { return limits_; }
  const CaptureBox& box() const { return box_; }

 private:
  StepLimits limits_;
  CaptureBox box_;
  double offset_min_m_, offset_max_m_;
  std::mt19937_64 rng_;
};

// "a,b,c" -> numbers; throws std::invalid_argument with `what` on a bad
// number or a count other than `count`.
std::vector<double> ParseNumberList(const std::string& text, std::size_t count, const std::string& what);

}  // namespace rockex::cli
