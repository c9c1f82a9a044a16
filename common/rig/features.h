// The model's quantities (ARCHITECTURE.md, paper eq. 6-7, 14): the bucket
// command as direction and length, the GP input xi built from the UKF state
// and the command, and angle wrapping. SI units, radians.
#pragma once

#include <Eigen/Core>

#include "gp/predictor.h"
#include "util/angle.h"

namespace rockex::rig {

inline constexpr int kStateDim = 5;  // x = [x_rb, z_rb, theta_r, theta_b, lambda_r]
using StateVector = Eigen::Matrix<double, kStateDim, 1>;
using InputVector = Eigen::Matrix<double, gp::kInputDim, 1>;

// Index of each quantity in xi (and, for the first five, in the state).
enum InputIndex : int { kXrb = 0, kZrb, kThetaR, kThetaB, kLambdaR, kPhi, kDLb, kDThetaB };

// Bucket command over one step, world frame: u_b = [dx_b, dz_b, dtheta_b].
struct BucketMotion {
  double dx_b_m = 0.0;
  double dz_b_m = 0.0;
  double dtheta_b_rad = 0.0;
};

// The same command as the GP sees it: u = (phi, dL_b, dtheta_b), eq. 7.
struct BucketAction {
  double phi_rad = 0.0;  // atan2(dz_b, dx_b), in (-pi, pi]; 0 when the bucket does not translate
  double dL_b_m = 0.0;   // hypot(dx_b, dz_b) >= 0
  double dtheta_b_rad = 0.0;
};

// The project's one wrap, to (-pi, pi] (util/angle.h).
using util::WrapAngle;

// eq. 7 and its inverse (dx_b = dL_b cos phi, dz_b = dL_b sin phi).
// ToMotion throws std::invalid_argument if dL_b < 0.
BucketAction ToAction(const BucketMotion& motion);
BucketMotion ToMotion(const BucketAction& action);

// The action as the model sees it once it has been sent as a motion:
// ToAction(ToMotion(a)) up to rounding. phi is undefined when the bucket does
// not translate; it is then 0, the value the estimator and the datasets give
// such a step. A controller scores this, not its raw (phi, dL_b): at
// dL_b = 0 a raw phi would ask the GP about an input the estimator never
// feeds it. Throws std::invalid_argument if dL_b < 0.
BucketAction CanonicalAction(const BucketAction& action);

// xi = [x_rb, z_rb, theta_r, theta_b, lambda_r, phi, dL_b, dtheta_b] (eq. 6).
InputVector BuildInput(const StateVector& state, const BucketAction& action);
// The inverse split of xi.
StateVector StateOf(const InputVector& input);
BucketAction ActionOf(const InputVector& input);

}  // namespace rockex::rig
