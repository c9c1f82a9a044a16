// The GP-UKF's measurement models. The rock (paper eq. 18): the
// motion-capture system measures the rock pose relative to the bucket, z =
// [x_rb, z_rb, theta_r] = H x with H = [I_3 0], plus N(0, R), R =
// diag(measurement variances) from the sensor specification. The bucket: the
// arm reports its own angle, z = theta_b = e_3^T x + N(0, variance); the
// paper's state carries theta_b but measures only the rock, so without this
// the filter's theta_b follows the commanded rotations alone.
#pragma once

#include "ukf/linear_measurement_model.h"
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
  std::vector<int> AngleRows() const override { return {kThetaR}; }

 private:
  Eigen::MatrixXd noise_;
};

// z = theta_b (rad), H = e_3^T (the state's kThetaB row), R = variance
// (rad^2), the one row an angle. variance must be > 0 and finite, else
// std::invalid_argument.
LinearMeasurementModel BucketAngleMeasurementModel(double variance);

}  // namespace rockex::ukf
