// Quantities of the rock-motion model (see features.h).
#include "rig/features.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rockex::rig {

BucketAction ToAction(const BucketMotion& motion) {
  BucketAction a;
  a.dL_b_m = std::hypot(motion.dx_b_m, motion.dz_b_m);
  a.phi_rad = a.dL_b_m > 0.0 ? WrapAngle(std::atan2(motion.dz_b_m, motion.dx_b_m)) : 0.0;
  a.dtheta_b_rad = motion.dtheta_b_rad;
  return a;
}

BucketMotion ToMotion(const BucketAction& action) {
  if (!(action.dL_b_m >= 0.0)) throw std::invalid_argument("ToMotion: dL_b must be >= 0");
  return {action.dL_b_m * std::cos(action.phi_rad), action.dL_b_m * std::sin(action.phi_rad), action.dtheta_b_rad};
}

BucketAction CanonicalAction(const BucketAction& action) {
  if (!(action.dL_b_m >= 0.0)) throw std::invalid_argument("CanonicalAction: dL_b must be >= 0");
  BucketAction a = action;
  a.phi_rad = a.dL_b_m > 0.0 ? WrapAngle(a.phi_rad) : 0.0;
  return a;
}

InputVector BuildInput(const StateVector& state, const BucketAction& action) {
  InputVector xi;
  xi.head<kStateDim>() = state;
  xi[kPhi] = action.phi_rad;
  xi[kDLb] = action.dL_b_m;
  xi[kDThetaB] = action.dtheta_b_rad;
  return xi;
}

StateVector StateOf(const InputVector& input) { return input.head<kStateDim>(); }

BucketAction ActionOf(const InputVector& input) { return {input[kPhi], input[kDLb], input[kDThetaB]}; }

}  // namespace rockex::rig
