// The paper's Fig. 7: the optimal command (phi, dL_b) of eq. 20 over a grid of
// relative rock positions (x_rb, z_rb), the other inputs fixed (the paper uses
// the training means), for the CLI to plot.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "control/optimizer.h"

namespace rockex::control {

struct OptimalMap {
  std::vector<double> x_rb_m;  // grid columns
  std::vector<double> z_rb_m;  // grid rows
  // Row i, column j belongs to (x_rb_m[j], z_rb_m[i]); NaN where Optimize failed.
  Eigen::MatrixXd phi_rad;
  Eigen::MatrixXd dl_m;
  Eigen::MatrixXd dtheta_rad;
  Eigen::MatrixXd cost;
  int failures = 0;        // grid points whose Optimize returned !ok
  long predict_calls = 0;  // over the whole map
};

// Runs optimizer.Optimize at every grid point with x^ = [x_rb, z_rb, theta_r,
// theta_b, lambda_r]. Throws std::invalid_argument on an empty grid or
// non-finite values.
OptimalMap ComputeOptimalMap(CaptureOptimizer& optimizer, const std::vector<double>& x_rb_m,
                             const std::vector<double>& z_rb_m, double theta_r_rad, double theta_b_rad,
                             double lambda_r_m);

}  // namespace rockex::control
