// Prior mean functions of the rock-motion model (see mean_function.h).
#include "gp/mean_function.h"

#include <cassert>
#include <cmath>

namespace rockex::gp {

namespace {
// Positions in xi (eq. 6; gp::kInputNames).
constexpr int kPhi = 5;
constexpr int kDLb = 6;
static_assert(kInputNames[kPhi] == "phi" && kInputNames[kDLb] == "dL_b");
}  // namespace

const char* MeanFunctionName(MeanFunction mean) {
  return mean == MeanFunction::kZero ? "zero" : "bucket_kinematic";
}

std::optional<MeanFunction> ParseMeanFunction(std::string_view name) {
  if (name == "zero") return MeanFunction::kZero;
  if (name == "bucket_kinematic") return MeanFunction::kBucketKinematic;
  return std::nullopt;
}

Eigen::MatrixXd EvaluateMean(MeanFunction mean, const Eigen::MatrixXd& inputs) {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(inputs.rows(), kOutputDim);
  AddMean(mean, inputs, m, nullptr);
  return m;
}

void AddMean(MeanFunction mean, const Eigen::MatrixXd& inputs, Eigen::MatrixXd& out_mean,
             Eigen::MatrixXd* mean_gradient) {
  if (mean == MeanFunction::kZero) return;
  assert(inputs.cols() == kInputDim && out_mean.rows() == inputs.rows() && out_mean.cols() == kOutputDim);
  assert(mean_gradient == nullptr ||
         (mean_gradient->rows() == inputs.rows() && mean_gradient->cols() == kOutputDim * kInputDim));
  for (Eigen::Index i = 0; i < inputs.rows(); ++i) {
    const double phi = inputs(i, kPhi), dl = inputs(i, kDLb);
    const double c = std::cos(phi), s = std::sin(phi);
    out_mean(i, 0) -= dl * c;
    out_mean(i, 1) -= dl * s;
    if (mean_gradient != nullptr) {
      (*mean_gradient)(i, 0 * kInputDim + kPhi) += dl * s;
      (*mean_gradient)(i, 0 * kInputDim + kDLb) -= c;
      (*mean_gradient)(i, 1 * kInputDim + kPhi) -= dl * c;
      (*mean_gradient)(i, 1 * kInputDim + kDLb) -= s;
    }
  }
}

}  // namespace rockex::gp
