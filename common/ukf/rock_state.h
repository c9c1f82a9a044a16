// The GP-UKF state layout (paper eq. 14) and the command u (eq. 6-7), shared
// by the estimator and the controller.
#pragma once

#include <Eigen/Core>

namespace rockex::ukf {

// x = [x_rb (m), z_rb (m), theta_r (rad), theta_b (rad), lambda_r (m)]; x_rb = x_rock - x_bucket_ref.
inline constexpr int kStateDim = 5;
inline constexpr int kXrb = 0;
inline constexpr int kZrb = 1;
inline constexpr int kThetaR = 2;
inline constexpr int kThetaB = 3;
inline constexpr int kLambdaR = 4;
using RockState = Eigen::Matrix<double, kStateDim, 1>;
using RockCovariance = Eigen::Matrix<double, kStateDim, kStateDim>;

// z = [x_rb (m), z_rb (m), theta_r (rad)] (eq. 18).
inline constexpr int kMeasurementDim = 3;
using RockMeasurement = Eigen::Matrix<double, kMeasurementDim, 1>;

// u = [phi (rad), dL_b (m), dtheta_b (rad)]: direction atan2(dz_b, dx_b),
// length hypot(dx_b, dz_b) and bucket rotation of one step.
inline constexpr int kCommandDim = 3;
inline constexpr int kPhi = 0;
inline constexpr int kDlB = 1;
inline constexpr int kDthetaB = 2;
using Command = Eigen::Matrix<double, kCommandDim, 1>;

// GP input columns (see gp/predictor.h): state columns 0..4, command columns 5..7.
inline constexpr int kXiCommandOffset = 5;

}  // namespace rockex::ukf
