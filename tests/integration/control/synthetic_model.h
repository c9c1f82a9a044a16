// A synthetic rock-motion model for tests and benchmarks: a rock that stays
// put, so the relative motion is minus the bucket's (dx_rb = -dL cos phi,
// dz_rb = -dL sin phi, dtheta_r = 0), plus 0.1 mm noise, over the input box
// of the paper's rig.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>

#include "gp/rock_motion_model.h"

namespace rockex::test {

inline void StillRockData(int n, uint64_t seed, Eigen::MatrixXd& x, Eigen::MatrixXd& y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1e-4);
  const double lo[8] = {-0.05, -0.05, -0.5, -0.3, 0.05, -std::numbers::pi, 0.0, -0.05};
  const double hi[8] = {0.25, 0.05, 0.5, 0.3, 0.25, std::numbers::pi, 0.02, 0.05};
  x.resize(n, 8);
  y.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 8; ++d) x(i, d) = lo[d] + (hi[d] - lo[d]) * u(rng);
    y(i, 0) = -x(i, 6) * std::cos(x(i, 5)) + noise(rng);
    y(i, 1) = -x(i, 6) * std::sin(x(i, 5)) + noise(rng);
    y(i, 2) = 1e-2 * noise(rng);
  }
}

// The model with fixed, sensible hyperparameters (no fitting: O(N^2) setup
// instead of O(N^3) per NLL evaluation), for benchmarks at N = 500, 1000.
inline std::unique_ptr<gp::RockMotionModel> StillRockModel(int n, uint64_t seed = 1) {
  Eigen::MatrixXd x, y;
  StillRockData(n, seed, x, y);
  gp::OutputHyperparameters h;
  for (int j = 0; j < 3; ++j) {
    h[j].length_scales.resize(8);
    h[j].length_scales << 0.2, 0.2, 1.0, 1.0, 0.2, 1.0, 0.02, 0.1;
    h[j].signal_variance = j < 2 ? 1e-4 : 1e-10;
    h[j].noise_variance = j < 2 ? 1e-8 : 1e-12;
  }
  std::string error;
  auto m = gp::RockMotionModel::Create(x, y, h, &error);
  if (!m) throw std::runtime_error("StillRockModel: " + error);
  return m;
}

}  // namespace rockex::test
