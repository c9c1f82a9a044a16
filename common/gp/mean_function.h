// The prior mean m(xi) of the rock-motion model: each output's GP models the
// residual y_j - m_j(xi), and a prediction is m(xi) plus the GP's (eq. 8-9
// with y - m in place of y). The paper's model is the zero mean: far from
// the training data its prediction falls back to "the rock moves with the
// bucket" (dx_rb = 0), which makes J the same for every command there, so
// argmin J stalls (dL_b = 0) or dives. The bucket-kinematic mean falls back
// to "the rock stays where it is while the bucket moves":
//   m(xi) = [-dL_b cos(phi), -dL_b sin(phi), 0]
// (the capture point moves by (dL_b cos phi, dL_b sin phi) in a step, eq. 7,
// so the rock's position relative to it changes by minus that), and the GP
// learns only how the soil and the bucket make the rock move.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "gp/predictor.h"

namespace rockex::gp {

enum class MeanFunction {
  kZero,             // m = 0 (the paper)
  kBucketKinematic,  // m = [-dL_b cos phi, -dL_b sin phi, 0]
};

// "zero" | "bucket_kinematic": the name in files' tool output and on command lines.
const char* MeanFunctionName(MeanFunction mean);
std::optional<MeanFunction> ParseMeanFunction(std::string_view name);

// m(xi) for each row of `inputs` (n x 8): n x 3.
Eigen::MatrixXd EvaluateMean(MeanFunction mean, const Eigen::MatrixXd& inputs);
// Adds m(xi) to `mean` (n x 3) and, when `mean_gradient` is non-null,
// dm/dxi to it (n x 24, column j * 8 + d = d m_j / d xi_d). Sizes are the
// caller's contract (debug-checked only: this is the prediction hot path).
void AddMean(MeanFunction mean, const Eigen::MatrixXd& inputs, Eigen::MatrixXd& out_mean,
             Eigen::MatrixXd* mean_gradient);

}  // namespace rockex::gp
