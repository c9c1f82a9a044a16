// FitCalibration (calibration_fit.h).
#include "natnet/calibration_fit.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/SVD>

namespace rockex::natnet {

CalibrationFit FitCalibration(const std::vector<Eigen::Vector3d>& mocap, const std::vector<Eigen::Vector3d>& world) {
  if (mocap.size() != world.size()) throw std::invalid_argument("calibration fit: mocap and world point counts differ");
  const std::size_t n = mocap.size();
  if (n < 3) throw std::invalid_argument("calibration fit: needs at least 3 point pairs, got " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!mocap[i].allFinite() || !world[i].allFinite()) {
      throw std::invalid_argument("calibration fit: pair " + std::to_string(i + 1) + " is not finite");
    }
  }
  Eigen::Vector3d cm = Eigen::Vector3d::Zero(), cw = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    cm += mocap[i];
    cw += world[i];
  }
  cm /= static_cast<double>(n);
  cw /= static_cast<double>(n);
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) h += (mocap[i] - cm) * (world[i] - cw).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  // Collinear (or coincident) points leave the rotation about their line free.
  if (!(s(1) > 1e-9 * std::max(1.0, s(0)))) {
    throw std::invalid_argument("calibration fit: the points are (nearly) collinear; move the bucket to poses that "
                                "span a plane");
  }
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
  const Eigen::Vector3d t = cw - r * cm;
  CalibrationFit fit{Calibration(Eigen::Quaterniond(r), t), 0.0, 0.0, {}};
  double sum2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double e = (r * mocap[i] + t - world[i]).norm();
    fit.residuals_m.push_back(e);
    sum2 += e * e;
    fit.max_residual_m = std::max(fit.max_residual_m, e);
  }
  fit.rms_residual_m = std::sqrt(sum2 / static_cast<double>(n));
  return fit;
}

}  // namespace rockex::natnet
