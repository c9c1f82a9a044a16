// The GP-UKF transition (paper eq. 16-17) as a batched UKF transition model:
// all 2n+1 sigma points go to the rock-motion model in ONE Predict call.
//
//   xi_i = [x_i(0..4), phi, dL_b, dtheta_b]                          (eq. 19)
//   f(x_i, u) = x_i + [GP_mu(xi_i); dtheta_b; 0]                     (eq. 16)
//   Q = diag(v_x, v_z, v_theta, sigma_theta^2, sigma_lambda^2)       (eq. 17)
// where v = GP predictive variance (latent + noise), chosen by
// ProcessNoiseMode:
//   kAtMeanPoint  v = GP_Sigma(xi_0), the variance at the mean sigma point
//                 (literally eq. 17: GP_Sigma(xi_{k-1}) at the estimate);
//   kWeightedMean v = max(sum_i Wm_i GP_Sigma(xi_i), min_i GP_Sigma(xi_i)),
//                 the unscented estimate of E[GP_Sigma] (the expected-variance
//                 term of the law of total variance); the floor guards against
//                 negative Wm_0 making it non-positive.
// v comes from the model as served: a model trained with `rockex train
// --calibrate-variance` (gp/gaussian_process.h, VarianceCalibration) gives
// an input-dependent v, larger where the rock's response is erratic (the
// cutting edge meeting it) and smaller elsewhere. What the time-averaged
// NIS on the simulator showed (README, "the estimator's consistency"): a
// model must be trained over the horizon it is run on (20-step training,
// 25-step trials: 3.7-4.6, overconfident once the bucket reaches the rock);
// the level of v varies with the training collection (1.9 to 3.3 for two
// collections of one recipe), which variance_scale below corrects; and the
// innovations have a heavy tail (rock tumbles) that no Gaussian filter
// reproduces, so the average of a few thousand NIS values spreads several
// times wider than its chi-square bounds.
// lambda_r in the GP input is clamped to [min_length_m, max_length_m]: a
// sigma point may spread below zero, and the GP is only meaningful on its
// training range. The propagated lambda_r itself is unchanged (eq. 16).
#pragma once

#include "gp/predictor.h"
#include "ukf/models.h"
#include "ukf/rock_state.h"

namespace rockex::ukf {

enum class ProcessNoiseMode { kAtMeanPoint, kWeightedMean };

struct GpTransitionConfig {
  // kWeightedMean by default: on the simulator (60 held-out trials of random
  // forward motion, `rockex lambda-study`) the time-averaged NIS is 3.03,
  // inside its 95 % bounds [2.88, 3.13], against 3.19 (outside) with
  // kAtMeanPoint; the lambda_r estimates are the same to 1 mm. The mean point
  // alone misses the GP variance at the spread-out sigma points (lambda_r
  // sigma points sit +-sqrt(5) prior sd away), so the filter is overconfident.
  ProcessNoiseMode noise_mode = ProcessNoiseMode::kWeightedMean;
  double bucket_angle_variance = 1e-6;  // sigma_theta^2 (rad^2): bucket angle tracking error per step
  double length_variance = 0.0;         // sigma_lambda^2 (m^2): 0 in the paper (constant rock)
  // lambda_r range (GP-input clamp and, in GpUkf, mean projection), 0 <
  // min < max. The estimator sets it to the model's training range of
  // lambda_r (ModelStatus or the model file; estimator_core.h): outside it
  // the GP, trained on a few lengths, only reverts to its prior mean, and a
  // wider range let a closed loop drift to lengths no rock has (0.3-0.45 m
  // seen for a 0.10 m rock). The defaults are the rig's rocks, 0.05-0.22 m
  // (paper Fig. 8; sim/rock.h kMin/kMaxRockLength_m).
  double min_length_m = 0.05;
  double max_length_m = 0.22;
  // Measurement noise inside each GP training target (dx_rb, dz_rb,
  // dtheta_r), subtracted from v: a target is the difference of two mocap
  // poses, so the GP's noise variance holds 2R of mocap noise besides the
  // process noise. In the filter the old pose's error is already in the
  // state covariance and the new one's is R at the update, so counting it in
  // Q too makes the filter conservative. v never drops below a quarter of
  // the GP variance (a model whose noise variance is under 2R). GpUkf sets
  // this to 2R with GpUkfConfig::subtract_target_noise (off by default).
  Eigen::Vector3d target_noise_variance = Eigen::Vector3d::Zero();
  // A tuning factor on the GP part of Q (v above, after the target noise is
  // taken out), > 0 and finite. 1 is eq. 17. A GP's variance level depends
  // on its training collection: two 1250-row collections of the same recipe
  // gave time-averaged NIS 3.35 and 1.88 over the same 240 held-out trials.
  // `rockex lambda-study --tune-noise-scale` fits this factor on tuning
  // recordings so that their NIS averages to dim(z) = 3 (Bar-Shalom, Li &
  // Kirubarajan sec. 5.4, filter tuning); a held-out run then checks it.
  double variance_scale = 1.0;
};

class GpTransition final : public TransitionModel {
 public:
  // Keeps a reference to `predictor` (must outlive this). Throws
  // std::invalid_argument on negative variances or 0 < min_length_m < max_length_m violated.
  GpTransition(gp::BatchPredictor& predictor, GpTransitionConfig config);

  // control = u (3). Returns kModelFailed with the predictor's error when
  // Predict returns !ok or a reply of the wrong shape.
  FilterStatus Propagate(const Eigen::MatrixXd& sigma_points, const Eigen::VectorXd& control,
                         const Eigen::VectorXd& mean_weights, Eigen::MatrixXd& propagated,
                         Eigen::MatrixXd& process_noise) override;

  // Replaces [min_length_m, max_length_m] from the next Propagate. Throws
  // std::invalid_argument unless 0 < min < max, finite (nothing changes then).
  void SetLengthRange(double min_length_m, double max_length_m);

  // Number of Predict calls made so far (1 per Propagate).
  long predict_calls() const { return predict_calls_; }
  // The model reply of the last successful Propagate (row 0 = mean sigma point).
  const gp::BatchPrediction& last_prediction() const { return prediction_; }
  const GpTransitionConfig& config() const { return config_; }

 private:
  gp::BatchPredictor& predictor_;
  GpTransitionConfig config_;
  Eigen::MatrixXd inputs_;
  gp::BatchPrediction prediction_;
  long predict_calls_ = 0;
};

}  // namespace rockex::ukf
