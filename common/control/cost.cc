// Capture cost (eq. 21-22) and its command gradient.
#include "control/cost.h"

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

double CaptureCost(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean, const Eigen::Vector3d& variance) {
  const double rx = x_rb_m + mean(kDx);
  const double rz = z_rb_m + mean(kDz);
  return variance(kDx) + variance(kDz) + rx * rx + rz * rz;
}

Eigen::Matrix<double, 2, 3> ResidualJacobian(const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient) {
  Eigen::Matrix<double, 2, 3> a;
  for (int k = 0; k < 3; ++k) {
    a(0, k) = Column(mean_gradient, kDx, k);
    a(1, k) = Column(mean_gradient, kDz, k);
  }
  return a;
}

Eigen::RowVector3d VarianceSumGradient(const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient) {
  Eigen::RowVector3d g;
  for (int k = 0; k < 3; ++k) g(k) = Column(variance_gradient, kDx, k) + Column(variance_gradient, kDz, k);
  return g;
}

Eigen::Vector3d CaptureCostGradient(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient) {
  const Eigen::Vector2d r(x_rb_m + mean(kDx), z_rb_m + mean(kDz));
  return (VarianceSumGradient(variance_gradient) + 2.0 * r.transpose() * ResidualJacobian(mean_gradient)).transpose();
}

}  // namespace rockex::control
