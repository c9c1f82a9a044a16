// Wrapped residuals and circular means for the UKF.
#include "ukf/angles.h"

#include <cmath>
#include <numbers>

namespace rockex::ukf {

Eigen::VectorXd WeightedMean(const Eigen::MatrixXd& points, const Eigen::VectorXd& weights,
                             const std::vector<int>& angle_rows) {
  const Eigen::Index m = points.cols();
  const Eigen::VectorXd ref = points.col(0);
  Eigen::VectorXd mean = ref;
  for (Eigen::Index i = 1; i < m; ++i) mean += weights(i) * (points.col(i) - ref);
  for (int r : angle_rows) {
    // sum_i w_i cos(d_i) = 1 - sum_{i>0} w_i (1 - cos d_i) = 1 - sum 2 w_i sin^2(d_i/2).
    double s = 0.0;
    double one_minus_c = 0.0;
    for (Eigen::Index i = 1; i < m; ++i) {
      const double d = WrapAngle(points(r, i) - ref(r));
      const double h = std::sin(0.5 * d);
      s += weights(i) * std::sin(d);
      one_minus_c += weights(i) * 2.0 * h * h;
    }
    mean(r) = WrapAngle(ref(r) + std::atan2(s, 1.0 - one_minus_c));
  }
  return mean;
}

Eigen::MatrixXd Residuals(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean,
                          const std::vector<int>& angle_rows) {
  Eigen::MatrixXd res = points.colwise() - mean;
  for (int r : angle_rows) {
    for (Eigen::Index i = 0; i < res.cols(); ++i) res(r, i) = WrapAngle(res(r, i));
  }
  return res;
}

void WrapRows(Eigen::Ref<Eigen::VectorXd> v, const std::vector<int>& angle_rows) {
  for (int r : angle_rows) v(r) = WrapAngle(v(r));
}

}  // namespace rockex::ukf
