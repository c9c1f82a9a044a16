// The rock-pose (eq. 18) and bucket-angle measurement models.
#include "ukf/rock_measurement_model.h"

#include <cmath>
#include <stdexcept>

namespace rockex::ukf {

RockMeasurementModel::RockMeasurementModel(const Eigen::Vector3d& variances) {
  if (!variances.allFinite() || (variances.array() <= 0.0).any()) {
    throw std::invalid_argument("RockMeasurementModel: variances must be finite and > 0");
  }
  noise_ = variances.asDiagonal();
}

LinearMeasurementModel BucketAngleMeasurementModel(double variance) {
  if (!(variance > 0.0) || !std::isfinite(variance)) {
    throw std::invalid_argument("BucketAngleMeasurementModel: variance must be finite and > 0");
  }
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(1, kStateDim);
  h(0, kThetaB) = 1.0;
  return LinearMeasurementModel(std::move(h), Eigen::MatrixXd::Constant(1, 1, variance), {0});
}

void RockMeasurementModel::Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const {
  measurements = sigma_points.topRows(kMeasurementDim);
}

}  // namespace rockex::ukf
