// A smooth synthetic rock-motion dataset for tests and benchmarks: 8 inputs
// drawn uniformly over ranges like the rig's, three smooth outputs plus
// Gaussian noise. Deterministic for a given seed.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <random>

namespace rockex::gp::testing {

struct SyntheticData {
  Eigen::MatrixXd inputs;   // n x 8
  Eigen::MatrixXd outputs;  // n x 3
};

// u in [-1, 1]^8 maps to xi = centre + half_width * u.
inline SyntheticData MakeSyntheticData(int n, unsigned seed = 7) {
  const double centre[8] = {-0.05, 0.0, 0.0, 0.0, 0.085, 0.0, 0.01, 0.0};
  const double half[8] = {0.10, 0.05, 0.5, 1.0, 0.035, 1.5, 0.01, 0.1};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 1.0);
  SyntheticData d;
  d.inputs.resize(n, 8);
  d.outputs.resize(n, 3);
  for (int i = 0; i < n; ++i) {
    double u[8];
    for (int k = 0; k < 8; ++k) {
      u[k] = uni(rng);
      d.inputs(i, k) = centre[k] + half[k] * u[k];
    }
    d.outputs(i, 0) = 0.01 * (std::sin(2.0 * u[0]) + 0.5 * (u[6] + 1.0) * std::cos(u[5]) + 0.3 * u[4] * u[1]) +
                      5e-4 * noise(rng);
    d.outputs(i, 1) = 0.01 * (std::cos(1.5 * u[1] + u[5]) * 0.5 * (u[6] + 1.0) + 0.2 * u[3]) + 5e-4 * noise(rng);
    d.outputs(i, 2) = 0.05 * (std::sin(u[2] + u[7]) + 0.3 * u[0] * u[4]) + 5e-3 * noise(rng);
  }
  return d;
}

}  // namespace rockex::gp::testing
