// GP-backed, batched UKF transition (eq. 16-17).
#include "ukf/gp_transition.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::ukf {

namespace {
void CheckLengthRange(double min_m, double max_m) {
  if (!(min_m > 0.0) || !(max_m > min_m) || !std::isfinite(max_m)) {
    throw std::invalid_argument("GpTransition: need 0 < min_length_m < max_length_m < inf");
  }
}
}  // namespace

GpTransition::GpTransition(gp::BatchPredictor& predictor, GpTransitionConfig config)
    : predictor_(predictor), config_(config) {
  if (!(config_.bucket_angle_variance >= 0.0) || !(config_.length_variance >= 0.0)) {
    throw std::invalid_argument("GpTransition: process variances must be >= 0");
  }
  if (!config_.target_noise_variance.allFinite() || (config_.target_noise_variance.array() < 0.0).any()) {
    throw std::invalid_argument("GpTransition: target_noise_variance must be finite and >= 0");
  }
  CheckLengthRange(config_.min_length_m, config_.max_length_m);
  if (!(config_.variance_scale > 0.0) || !std::isfinite(config_.variance_scale)) {
    throw std::invalid_argument("GpTransition: variance_scale must be > 0 and finite");
  }
}

void GpTransition::SetLengthRange(double min_length_m, double max_length_m) {
  CheckLengthRange(min_length_m, max_length_m);
  config_.min_length_m = min_length_m;
  config_.max_length_m = max_length_m;
}

FilterStatus GpTransition::Propagate(const Eigen::MatrixXd& sigma_points, const Eigen::VectorXd& control,
                                     const Eigen::VectorXd& mean_weights, Eigen::MatrixXd& propagated,
                                     Eigen::MatrixXd& process_noise) {
  if (sigma_points.rows() != kStateDim || control.size() != kCommandDim ||
      mean_weights.size() != sigma_points.cols()) {
    throw std::invalid_argument("GpTransition::Propagate: expects a 5-state, a 3-command and matching weights");
  }
  const Eigen::Index m = sigma_points.cols();
  inputs_.resize(m, gp::kInputDim);
  inputs_.leftCols(kStateDim) = sigma_points.transpose();
  for (Eigen::Index i = 0; i < m; ++i) {
    inputs_(i, kLambdaR) = std::clamp(inputs_(i, kLambdaR), config_.min_length_m, config_.max_length_m);
  }
  inputs_.rightCols(kCommandDim).rowwise() = control.transpose();
  ++predict_calls_;
  const gp::PredictStatus ps = predictor_.Predict(inputs_, /*want_gradient=*/false, prediction_);
  if (!ps.ok) return FilterStatus::Fail(FilterError::kModelFailed, "GP predict failed: " + ps.error);
  if (prediction_.mean.rows() != m || prediction_.mean.cols() != gp::kOutputDim ||
      prediction_.variance.rows() != m || prediction_.variance.cols() != gp::kOutputDim) {
    return FilterStatus::Fail(FilterError::kModelFailed, "GP predict returned a reply of the wrong shape");
  }
  if (!prediction_.mean.allFinite() || !prediction_.variance.allFinite() ||
      (prediction_.variance.array() < 0.0).any()) {
    return FilterStatus::Fail(FilterError::kModelFailed, "GP predict returned non-finite or negative values");
  }
  propagated = sigma_points;
  propagated.topRows(gp::kOutputDim) += prediction_.mean.transpose();
  propagated.row(kThetaB).array() += control(kDthetaB);

  Eigen::Vector3d v;
  if (config_.noise_mode == ProcessNoiseMode::kAtMeanPoint) {
    v = prediction_.variance.row(0).transpose();
  } else {
    v = (prediction_.variance.transpose() * mean_weights);
    v = v.cwiseMax(prediction_.variance.colwise().minCoeff().transpose());
  }
  v = config_.variance_scale * (v - config_.target_noise_variance).cwiseMax(0.25 * v);
  process_noise.setZero(kStateDim, kStateDim);
  process_noise.diagonal() << v, config_.bucket_angle_variance, config_.length_variance;
  return FilterStatus::Ok();
}

}  // namespace rockex::ukf
