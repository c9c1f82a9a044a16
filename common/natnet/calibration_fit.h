// Fits the mocap-to-world calibration (calibration.h) from paired points:
// where the mocap saw the bucket's rigid body and where the arm said its
// capture point was, for several arm poses (`rockex calibrate`).
//
//   minimise sum_i | R * p_mocap_i + t - p_world_i |^2  over rotations R, t
//
// solved in closed form (Kabsch/Umeyama without scale: the SVD of the
// cross-covariance of the centred points, with the reflection fix). Needs at
// least 3 pairs that are not collinear. The residuals say how well a rigid
// transform explains the pairs; a large one usually means the rigid body's
// pivot in Motive is not at the bucket's capture point (so it moves with the
// bucket's angle), or a pair is wrong.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "natnet/calibration.h"

namespace rockex::natnet {

struct CalibrationFit {
  Calibration calibration;
  double rms_residual_m = 0.0;
  double max_residual_m = 0.0;
  std::vector<double> residuals_m;  // per pair, |R p_mocap + t - p_world|
};

// Throws std::invalid_argument for fewer than 3 pairs, different lengths,
// non-finite values or (nearly) collinear points.
CalibrationFit FitCalibration(const std::vector<Eigen::Vector3d>& mocap_m, const std::vector<Eigen::Vector3d>& world_m);

}  // namespace rockex::natnet
