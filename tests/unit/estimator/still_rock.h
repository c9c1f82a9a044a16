// An analytic stand-in for the rock-motion model in the estimator tests:
// the rock stays put, so the relative position changes by minus the bucket
// move (dx_rb = -dL cos phi, dz_rb = -dL sin phi), dtheta_r = 0.
#pragma once

#include <cmath>

#include "estimator/estimator_core.h"
#include "gp/predictor.h"

namespace rockex::estimator::testing {

class StillRock final : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool, gp::BatchPrediction& out) override {
    ++calls;
    if (fail) return {false, "model server unreachable (injected)"};
    out.mean.resize(in.rows(), 3);
    out.variance.setConstant(in.rows(), 3, variance);
    for (Eigen::Index i = 0; i < in.rows(); ++i) {
      out.mean(i, 0) = -in(i, 6) * std::cos(in(i, 5));
      out.mean(i, 1) = -in(i, 6) * std::sin(in(i, 5));
      out.mean(i, 2) = 0.0;
    }
    return {};
  }
  double variance = 1e-6;
  bool fail = false;
  int calls = 0;
};

// The domain the tests give it (an analytic model has no training range):
// the rig's rocks, 0.05-0.22 m, and collect's 0.02 m steps (so steps up to
// 0.025 m go through the model, with the default 5 mm extrapolation).
inline ModelDomain StillRockDomain() { return {0.05, 0.22, 0.02}; }

// A config with that domain.
inline EstimatorConfig StillRockConfig() {
  EstimatorConfig c;
  c.model_domain = StillRockDomain();
  return c;
}

}  // namespace rockex::estimator::testing
