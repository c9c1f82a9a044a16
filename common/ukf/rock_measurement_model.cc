// Linear rock-pose measurement model (eq. 18).
#include "ukf/rock_measurement_model.h"

#include <stdexcept>

namespace rockex::ukf {

RockMeasurementModel::RockMeasurementModel(const Eigen::Vector3d& variances) {
  if (!variances.allFinite() || (variances.array() <= 0.0).any()) {
    throw std::invalid_argument("RockMeasurementModel: variances must be finite and > 0");
  }
  noise_ = variances.asDiagonal();
}

void RockMeasurementModel::Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const {
  measurements = sigma_points.topRows(kMeasurementDim);
}

}  // namespace rockex::ukf
