// Fig. 7 map of optimal commands over (x_rb, z_rb).
#include "control/optimal_map.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace rockex::control {

OptimalMap ComputeOptimalMap(CaptureOptimizer& optimizer, const std::vector<double>& x_rb_m,
                             const std::vector<double>& z_rb_m, double theta_r_rad, double theta_b_rad,
                             double lambda_r_m) {
  if (x_rb_m.empty() || z_rb_m.empty()) throw std::invalid_argument("ComputeOptimalMap: empty grid");
  const auto rows = static_cast<Eigen::Index>(z_rb_m.size());
  const auto cols = static_cast<Eigen::Index>(x_rb_m.size());
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  OptimalMap map;
  map.x_rb_m = x_rb_m;
  map.z_rb_m = z_rb_m;
  map.phi_rad = Eigen::MatrixXd::Constant(rows, cols, kNaN);
  map.dl_m = map.phi_rad;
  map.dtheta_rad = map.phi_rad;
  map.cost = map.phi_rad;
  for (Eigen::Index i = 0; i < rows; ++i) {
    for (Eigen::Index j = 0; j < cols; ++j) {
      const RockState x(x_rb_m[j], z_rb_m[i], theta_r_rad, theta_b_rad, lambda_r_m);
      if (!x.allFinite()) throw std::invalid_argument("ComputeOptimalMap: non-finite grid value");
      const OptimizeResult r = optimizer.Optimize(x);
      map.predict_calls += r.predict_calls;
      if (!r.ok) {
        ++map.failures;
        continue;
      }
      map.phi_rad(i, j) = r.u(ukf::kPhi);
      map.dl_m(i, j) = r.u(ukf::kDlB);
      map.dtheta_rad(i, j) = r.u(ukf::kDthetaB);
      map.cost(i, j) = r.cost;
    }
  }
  return map;
}

}  // namespace rockex::control
