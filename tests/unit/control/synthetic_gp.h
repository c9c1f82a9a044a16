// A real GP rock-motion model for the control tests: the three GPs
// conditioned on the smooth synthetic dataset of the gp tests, with fixed
// hyperparameters (length scales short enough in x_rb, z_rb that a belief
// a few mm wide sees the mean bend and the variance change).
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "gp/rock_motion_model.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::control::testing {

inline std::unique_ptr<gp::RockMotionModel> MakeSyntheticGp(int rows = 150, unsigned seed = 5) {
  const gp::testing::SyntheticData d = gp::testing::MakeSyntheticData(rows, seed);
  gp::OutputHyperparameters hs;
  const double sf2[3] = {1e-4, 8e-5, 2e-3};
  const double sn2[3] = {2e-6, 1e-6, 3e-5};
  for (int j = 0; j < 3; ++j) {
    hs[j].signal_variance = sf2[j];
    hs[j].noise_variance = sn2[j];
    hs[j].prior_mean = 0.0;
    hs[j].length_scales.resize(8);
    hs[j].length_scales << 0.03, 0.03, 0.6, 1.2, 0.04, 1.0, 0.01, 0.2;
  }
  std::string error;
  auto model = gp::RockMotionModel::Create(d.inputs, d.outputs, hs, &error);
  if (!model) throw std::runtime_error("MakeSyntheticGp: " + error);
  return model;
}

}  // namespace rockex::control::testing
