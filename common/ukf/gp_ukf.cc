// GP-UKF: the paper's rock estimator (eq. 14-19).
#include "ukf/gp_ukf.h"

#include <algorithm>
#include <stdexcept>

namespace rockex::ukf {

namespace {
UkfConfig MakeUkfConfig(const SigmaPointParams& sigma) {
  UkfConfig c;
  c.sigma = sigma;
  c.state_angle_indices = {kThetaR, kThetaB};
  return c;
}
GpTransitionConfig WithTargetNoise(const GpUkfConfig& c) {
  GpTransitionConfig t = c.transition;
  if (c.subtract_target_noise) t.target_noise_variance = 2.0 * c.measurement_variance;
  return t;
}
}  // namespace

GpUkf::GpUkf(gp::BatchPredictor& predictor, GpUkfConfig config)
    : config_(config),
      transition_(predictor, WithTargetNoise(config)),
      measurement_(config.measurement_variance),
      filter_(kStateDim, MakeUkfConfig(config.sigma)) {}

void GpUkf::Initialize(const RockState& mean, const RockCovariance& covariance) {
  if (!(mean(kLambdaR) >= config_.transition.min_length_m && mean(kLambdaR) <= config_.transition.max_length_m)) {
    throw std::invalid_argument("GpUkf::Initialize: lambda_r outside [min_length_m, max_length_m]");
  }
  filter_.Initialize(mean, covariance);
}

FilterStatus GpUkf::Predict(const Command& u) {
  if (!u.allFinite()) throw std::invalid_argument("GpUkf::Predict: non-finite command");
  return filter_.Predict(transition_, u);
}

void GpUkf::SetLengthRange(double min_length_m, double max_length_m) {
  transition_.SetLengthRange(min_length_m, max_length_m);  // validates
  config_.transition.min_length_m = min_length_m;
  config_.transition.max_length_m = max_length_m;
  if (filter_.initialized()) ProjectLength();
}

void GpUkf::ProjectLength() {
  Eigen::VectorXd mean = filter_.mean();
  mean(kLambdaR) = std::clamp(mean(kLambdaR), config_.transition.min_length_m, config_.transition.max_length_m);
  filter_.SetMean(mean);
}

FilterStatus GpUkf::Update(const MeasurementModel& measurement, const Eigen::VectorXd& z, UpdateInfo* info) {
  const FilterStatus status = filter_.Update(measurement, z, info);
  if (status.ok()) ProjectLength();
  return status;
}

GpUkfStepResult GpUkf::Update(const RockMeasurement& z) {
  GpUkfStepResult result;
  UpdateInfo info;
  result.status = Update(measurement_, z, &info);
  if (!result.status.ok()) return result;
  result.updated = true;
  result.innovation = info.innovation;
  result.nis = info.nis;
  return result;
}

GpUkfStepResult GpUkf::Step(const Command& u, const std::optional<RockMeasurement>& z) {
  GpUkfStepResult result;
  result.status = Predict(u);
  if (!result.status.ok()) return result;
  result.predicted = true;
  if (!z.has_value()) return result;
  GpUkfStepResult update = Update(*z);
  update.predicted = true;
  return update;
}

}  // namespace rockex::ukf
