// A linear measurement model for the UKF: z = H x + v, v ~ N(0, R). Through
// UnscentedKalmanFilter::Update it is the Kalman update
//   S = H P H^T + R,  K = P H^T S^-1,  x+ = x + K (z - H x),  P+ = P - K S K^T
// (sigma points carry P's first two moments through a linear H exactly),
// with the filter's wrapped residuals and circular means on angle rows.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ukf/models.h"

namespace rockex::ukf {

class LinearMeasurementModel final : public MeasurementModel {
 public:
  // h: nz x n (nz >= 1), finite; r: nz x nz, finite, symmetric (|R - R^T| <=
  // 1e-12 max|R|) and positive definite; angle_rows: rows of z that are
  // angles (rad), each in [0, nz). Throws std::invalid_argument otherwise.
  LinearMeasurementModel(Eigen::MatrixXd h, Eigen::MatrixXd r, std::vector<int> angle_rows = {});

  int MeasurementDim() const override { return static_cast<int>(h_.rows()); }
  // Throws std::invalid_argument unless sigma_points has H.cols() rows (a
  // model built for another state).
  void Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const override;
  Eigen::MatrixXd MeasurementNoise() const override { return r_; }
  std::vector<int> AngleRows() const override { return angle_rows_; }
  const Eigen::MatrixXd& h() const { return h_; }

 private:
  Eigen::MatrixXd h_, r_;
  std::vector<int> angle_rows_;
};

}  // namespace rockex::ukf
