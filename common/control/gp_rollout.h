// The GP rock-motion model rolled forward one bucket command with its
// uncertainty propagated by the unscented transform, for the look-ahead
// controller (lookahead.h): many (belief, command) pairs in ONE Predict.
//
// A belief holds the rock's relative pose s = [x_rb, z_rb, theta_r] ~ N(m, P)
// (m, m, rad); theta_b and lambda_r are exact (the bucket angle is commanded,
// the rock's length does not change: eq. 16). One step with command u:
//   chi_i, Wm_i, Wc_i = scaled sigma points of N(m, P) (ukf/sigma_points.h,
//                       n = 3, 7 points); a point belief (P = 0) is its one
//                       point with Wm = 1, Wc = 0
//   xi_i = [clamp(chi_i, theta_b, lambda_r), CanonicalAction(u)]   (eq. 19;
//          the state clamped into the model's domain as CaptureOptimizer does)
//   y_i  = chi_i + GP_mu(xi_i)                                     (eq. 16)
//   m'   = sum_i Wm_i y_i   (theta_r as a circular mean, ukf/angles.h)
//   P'   = sum_i Wc_i (y_i - m')(y_i - m')^T + diag(v),
//   v    = max(sum_i Wm_i GP_Sigma(xi_i), min_i GP_Sigma(xi_i))
//          (law of total variance: the spread of the means plus the expected
//          GP variance, the estimate GpTransition's kWeightedMean uses; the
//          floor only matters for a negative Wm_0, i.e. alpha < 1)
//   theta_b' = WrapAngle(theta_b + dtheta_b),  lambda_r' = lambda_r
// and the expected squared rock-to-bucket distance after the step
//   c = E[x_rb'^2 + z_rb'^2] = P'_xx + P'_zz + m'_x^2 + m'_z^2   (m^2),
// computed with CaptureCost (cost.h), so that for a point belief c is J of
// eq. 21-22 bit for bit. Unlike GpTransition (the estimator's transition),
// v is the model's predictive variance as served, with none of the
// filter's tuning (target noise, variance_scale, sigma_theta): the
// controller's J of eq. 22 uses it so too.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "control/cost.h"
#include "control/optimizer.h"
#include "gp/predictor.h"
#include "ukf/sigma_points.h"

namespace rockex::control {

struct RockBelief {
  RockState mean = RockState::Zero();                    // [x_rb, z_rb, theta_r, theta_b, lambda_r]
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of [x_rb, z_rb, theta_r] (m^2, rad^2); 0: a point
};

// One (belief, command) pair after the step.
struct BeliefStep {
  RockBelief next;
  double expected_distance_sq = 0.0;  // c above (m^2)
};

class GpRollout {
 public:
  // Keeps a reference to `predictor`. The sigma-point parameters as
  // ukf::SigmaPointParams (alpha = 1, beta = 2, kappa = 0 by default: with
  // n = 3, Wm_0 = 0 and every weight >= 0). Throws std::invalid_argument
  // when they are out of range (ukf::MakeSigmaWeights).
  // expected_distance_sq is measured in `metric` (cost.h; default Euclidean).
  explicit GpRollout(gp::BatchPredictor& predictor, ukf::SigmaPointParams sigma = {}, CaptureMetric metric = {});

  // Moves beliefs[i] by commands[i] (u = [phi, dL_b, dtheta_b]) for every i,
  // in ONE Predict of sum_i rows_i rows (1 for a point belief, 7 otherwise),
  // no gradients. Throws std::invalid_argument on an empty batch, sizes that
  // differ, a non-finite belief or command, or an asymmetric covariance.
  // Returns !ok with the reason (and `out` unspecified) when the Predict
  // fails, replies with the wrong shape or non-finite or negative values,
  // or a covariance has no Cholesky factor (not positive definite).
  gp::PredictStatus Step(const std::vector<RockBelief>& beliefs, const std::vector<Command>& commands,
                         const StateDomain& domain, std::vector<BeliefStep>& out);

  // What Step gives a point belief at x for command u when the model's
  // prediction at [x (clamped), u] is already known (mean, variance: one row
  // [dx_rb, dz_rb, dtheta_r]): no model call. expected_distance_sq is then
  // CaptureCost(x_rb, z_rb, mean, variance, metric) exactly.
  static BeliefStep FromPrediction(const RockState& x, const Command& u, const Eigen::Vector3d& mean,
                                   const Eigen::Vector3d& variance, const CaptureMetric& metric = {});

  // Rows a belief puts in a Step's request: 1 for a point, 7 otherwise.
  static int RowsFor(const RockBelief& belief);
  long predict_calls() const { return predict_calls_; }  // over this object's life
  long rows() const { return rows_; }

 private:
  gp::BatchPredictor& predictor_;
  ukf::SigmaWeights weights_;
  CaptureMetric metric_;
  Eigen::MatrixXd inputs_;
  gp::BatchPrediction prediction_;
  long predict_calls_ = 0;
  long rows_ = 0;
};

}  // namespace rockex::control
