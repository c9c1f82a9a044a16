// Capture cost (eq. 21-22) and its command gradient.
#include "control/cost.h"

#include <cmath>

namespace rockex::control {

namespace {
constexpr int kDx = 0;
constexpr int kDz = 1;
double Column(const Eigen::Ref<const Eigen::RowVectorXd>& g, int output, int command) {
  return g(output * gp::kInputDim + ukf::kXiCommandOffset + command);
}
}  // namespace

GpInput BuildGpInput(const RockState& x_hat, const Command& u) {
  GpInput xi;
  xi << x_hat.transpose(), u.transpose();
  return xi;
}

double CaptureDistance(double x_rb_m, double z_rb_m, const CaptureMetric& metric) {
  return std::sqrt(x_rb_m * x_rb_m + metric.z_weight * z_rb_m * z_rb_m);
}

double VarianceSum(const Eigen::Vector3d& variance, const CaptureMetric& metric) {
  return variance(kDx) + metric.z_weight * variance(kDz);
}

Eigen::Vector2d CaptureResidual(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean, const CaptureMetric& metric) {
  return {x_rb_m + mean(kDx), std::sqrt(metric.z_weight) * (z_rb_m + mean(kDz))};
}

double CaptureCost(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean, const Eigen::Vector3d& variance,
                   const CaptureMetric& metric) {
  if (metric.z_weight == 1.0) {  // the paper's J, term for term
    const double rx = x_rb_m + mean(kDx);
    const double rz = z_rb_m + mean(kDz);
    return variance(kDx) + variance(kDz) + rx * rx + rz * rz;
  }
  return VarianceSum(variance, metric) + CaptureResidual(x_rb_m, z_rb_m, mean, metric).squaredNorm();
}

Eigen::Matrix<double, 2, 3> ResidualJacobian(const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient,
                                             const CaptureMetric& metric) {
  const double sz = metric.z_weight == 1.0 ? 1.0 : std::sqrt(metric.z_weight);
  Eigen::Matrix<double, 2, 3> a;
  for (int k = 0; k < 3; ++k) {
    a(0, k) = Column(mean_gradient, kDx, k);
    a(1, k) = sz * Column(mean_gradient, kDz, k);
  }
  return a;
}

Eigen::RowVector3d VarianceSumGradient(const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient,
                                       const CaptureMetric& metric) {
  Eigen::RowVector3d g;
  for (int k = 0; k < 3; ++k) {
    g(k) = Column(variance_gradient, kDx, k) + metric.z_weight * Column(variance_gradient, kDz, k);
  }
  return g;
}

Eigen::Vector3d CaptureCostGradient(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient,
                                    const CaptureMetric& metric) {
  const Eigen::Vector2d r = CaptureResidual(x_rb_m, z_rb_m, mean, metric);
  return (VarianceSumGradient(variance_gradient, metric) + 2.0 * r.transpose() * ResidualJacobian(mean_gradient, metric))
      .transpose();
}

}  // namespace rockex::control
