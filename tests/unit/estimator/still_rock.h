// An analytic stand-in for the rock-motion model in the estimator tests:
// the rock stays put, so the relative position changes by minus the bucket
// move (dx_rb = -dL cos phi, dz_rb = -dL sin phi), dtheta_r = 0.
#pragma once

#include <cmath>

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

}  // namespace rockex::estimator::testing
