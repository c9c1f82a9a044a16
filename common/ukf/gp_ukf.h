// The GP-UKF of the paper (eq. 14-19, after Ko & Fox): a UKF whose transition
// is the GP rock-motion model, estimating the rock pose relative to the
// bucket and the unmeasured rock length lambda_r online.
//
// One Step = one Predict call to the model (all 2n+1 = 11 sigma points in one
// batch) + one measurement update when a measurement is available; without a
// measurement (tracking lost) it only predicts, so the covariance grows.
// lambda_r only moves through its cross-covariance with the measured states,
// i.e. because the GP's predicted motion depends on lambda_r.
//
// Positivity of lambda_r: the state keeps lambda_r in metres (so the
// published covariance is in paper units) and, after every update, the mean
// is projected onto [min_length_m, max_length_m] (the covariance is left
// unchanged, which is conservative); GP inputs of sigma points are clamped to
// the same range (see GpTransition). A log-length state was rejected: it
// skews the Gaussian on lambda_r, and the mean/covariance reported to the
// controller and in RockEstimate would need a moment conversion.
//
// Angles theta_r and theta_b (state rows 2, 3; measurement row 2) use wrapped
// residuals and circular means.
//
// Other measurements of the same state (the bucket's own angle,
// BucketAngleMeasurementModel) go through the same filter update,
// Update(model, z), with the same lambda_r projection afterwards.
//
// On a failed step (status !ok, e.g. the model server did not answer) the
// estimate is unchanged; the caller marks it stale.
#pragma once

#include <limits>
#include <optional>

#include "gp/predictor.h"
#include "ukf/gp_transition.h"
#include "ukf/rock_measurement_model.h"
#include "ukf/rock_state.h"
#include "ukf/ukf.h"

namespace rockex::ukf {

struct GpUkfConfig {
  SigmaPointParams sigma;  // default alpha = 1, beta = 2, kappa = 0: non-negative weights for n = 5
  GpTransitionConfig transition;
  // R = diag of these (eq. 18), from the sensor spec: OptiTrack Flex3 rigid
  // body, ~1 mm position and ~0.01 rad orientation (1 sigma).
  Eigen::Vector3d measurement_variance = Eigen::Vector3d(1e-6, 1e-6, 1e-4);
  // Sets transition.target_noise_variance = 2 R: the GP's training targets
  // are differences of two mocap poses (see GpTransitionConfig). Off by
  // default: measured with `rockex lambda-study --target-noise` (3 models x
  // 2 seeds of 60 trials) it brings the bulk of the NIS closer to chi2 (median
  // +12-15 %) but the time-averaged NIS, dominated by ~1 % of steps far in
  // the tail, moved further outside its bounds in 4 of the 6 runs.
  bool subtract_target_noise = false;
};

struct GpUkfStepResult {
  // !ok: see `predicted`. If the predict failed nothing changed (the
  // estimate is stale); if only the update failed the estimate is the
  // predicted one (as if tracking were lost).
  FilterStatus status;
  bool predicted = false;  // the time update succeeded
  bool updated = false;    // a measurement was fused (false: predict only)
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();  // z - z^ when updated
  double nis = std::numeric_limits<double>::quiet_NaN();  // when updated, else NaN
};

class GpUkf {
 public:
  // Keeps a reference to `predictor`. Throws std::invalid_argument on a bad config.
  GpUkf(gp::BatchPredictor& predictor, GpUkfConfig config);

  // Throws std::invalid_argument on non-finite/asymmetric input or
  // lambda_r outside [min_length_m, max_length_m].
  void Initialize(const RockState& mean, const RockCovariance& covariance);

  // Replaces the lambda_r range (GP-input clamp and mean projection; e.g.
  // the model server swapped to a model trained on other rocks). From the
  // next Predict on; an initialised mean's lambda_r is projected into it now
  // (covariance unchanged, as after an update). Throws std::invalid_argument
  // unless 0 < min_length_m < max_length_m, both finite; nothing changes then.
  void SetLengthRange(double min_length_m, double max_length_m);

  // Predict with u = [phi, dL_b, dtheta_b], then update with z if present.
  GpUkfStepResult Step(const Command& u, const std::optional<RockMeasurement>& z);
  // The two halves, for callers that interleave them differently.
  FilterStatus Predict(const Command& u);
  GpUkfStepResult Update(const RockMeasurement& z);
  // Update with any measurement model of this state (5 columns), then the
  // lambda_r projection. Throws as UnscentedKalmanFilter::Update (wrong
  // size, non-finite z); a numerical failure is the status, the estimate
  // then unchanged. `info` may be null.
  FilterStatus Update(const MeasurementModel& measurement, const Eigen::VectorXd& z, UpdateInfo* info = nullptr);

  bool initialized() const { return filter_.initialized(); }
  RockState mean() const { return filter_.mean(); }
  RockCovariance covariance() const { return filter_.covariance(); }
  // Number of BatchPredictor::Predict calls so far (1 per Predict/Step).
  long predict_calls() const { return transition_.predict_calls(); }
  const GpUkfConfig& config() const { return config_; }

 private:
  void ProjectLength();  // lambda_r of the mean into [min_length_m, max_length_m]

  GpUkfConfig config_;
  GpTransition transition_;
  RockMeasurementModel measurement_;
  UnscentedKalmanFilter filter_;
};

}  // namespace rockex::ukf
