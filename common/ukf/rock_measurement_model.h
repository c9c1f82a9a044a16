// The GP-UKF measurement model (paper eq. 18): the motion-capture system
// measures the rock pose relative to the bucket, z = [x_rb, z_rb, theta_r] =
// H x with H = [I_3 0], plus N(0, R), R = diag(measurement variances) from the
// sensor specification.
#pragma once

#include "ukf/models.h"
#include "ukf/rock_state.h"

namespace rockex::ukf {

class RockMeasurementModel final : public MeasurementModel {
 public:
  // variances = [Var x_rb (m^2), Var z_rb (m^2), Var theta_r (rad^2)]; each
  // must be > 0 and finite, else std::invalid_argument.
  explicit RockMeasurementModel(const Eigen::Vector3d& variances);

  int MeasurementDim() const override { return kMeasurementDim; }
  void Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const override;
  Eigen::MatrixXd MeasurementNoise() const override { return noise_; }

 private:
  Eigen::MatrixXd noise_;
};

}  // namespace rockex::ukf
