// z = H x + v as a UKF measurement model.
#include "ukf/linear_measurement_model.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace rockex::ukf {

LinearMeasurementModel::LinearMeasurementModel(Eigen::MatrixXd h, Eigen::MatrixXd r, std::vector<int> angle_rows)
    : h_(std::move(h)), r_(std::move(r)), angle_rows_(std::move(angle_rows)) {
  if (h_.rows() < 1 || h_.cols() < 1) throw std::invalid_argument("LinearMeasurementModel: H is empty");
  if (r_.rows() != h_.rows() || r_.cols() != h_.rows()) {
    throw std::invalid_argument("LinearMeasurementModel: R must be " + std::to_string(h_.rows()) + " x " +
                                std::to_string(h_.rows()));
  }
  if (!h_.allFinite() || !r_.allFinite()) throw std::invalid_argument("LinearMeasurementModel: non-finite H or R");
  const double scale = std::max(r_.cwiseAbs().maxCoeff(), 1e-300);
  if ((r_ - r_.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale) {
    throw std::invalid_argument("LinearMeasurementModel: R is not symmetric");
  }
  if (Eigen::LLT<Eigen::MatrixXd>(r_).info() != Eigen::Success) {
    throw std::invalid_argument("LinearMeasurementModel: R is not positive definite");
  }
  for (int i : angle_rows_) {
    if (i < 0 || i >= h_.rows()) {
      throw std::invalid_argument("LinearMeasurementModel: angle row out of range: " + std::to_string(i));
    }
  }
}

void LinearMeasurementModel::Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const {
  if (sigma_points.rows() != h_.cols()) {
    throw std::invalid_argument("LinearMeasurementModel: H has " + std::to_string(h_.cols()) +
                                " columns, the state " + std::to_string(sigma_points.rows()) + " rows");
  }
  measurements.noalias() = h_ * sigma_points;
}

}  // namespace rockex::ukf
