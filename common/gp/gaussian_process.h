// One output's GP conditioned on training data (paper eq. 8-9), with the
// factorisation precomputed so that batched prediction is two BLAS-3 steps.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "gp/kernel.h"
#include "gp/triangular.h"

namespace rockex::gp {

// Prediction for n query points, row i for query row i.
struct GpPrediction {
  Eigen::VectorXd mean;               // n: m + k_*^T K_y^-1 (y - m)              (eq. 8)
  Eigen::VectorXd variance;           // n: k_** - k_*^T K_y^-1 k_* + sigma_n^2    (eq. 9 + noise)
  Eigen::MatrixXd mean_gradient;      // n x D, d mean / d xi (only when asked)
  Eigen::MatrixXd variance_gradient;  // n x D, d variance / d xi (only when asked)
};

// Local calibration of the predictive variance (optional, off unless fitted
// or loaded): the GP's noise is one constant, but a rock's response is not
// equally noisy everywhere (a cutting edge meeting the rock makes it tumble
// or not). With z_i^2 the squared standardised leave-one-out residual of
// training point i (its LOO error squared over its LOO predictive variance,
// 1 on average for a calibrated GP) and w_i(x) = (k(x, x_i) / sigma_f^2)^(1/h^2)
// in (0, 1] the GP's own kernel weights with its length scales times h, the
// predictive variance is scaled by
//   r(x) = (c + sum_i w_i(x) z_i^2) / (c + sum_i w_i(x)),
// a kernel-weighted local mean of z^2 that reverts to 1 (the GP as trained)
// away from the data, with c the weight of that prior (in units of one
// training point at zero distance). h < 1 because the noise level changes
// over shorter distances than the mean does (the mean's length scales span
// the contact and no-contact regions alike). c and h are chosen by
// maximising the leave-one-out Gaussian log likelihood of the residuals
// under the scaled variance (FitVarianceCalibration). The mean is unchanged.
struct VarianceCalibration {
  Eigen::VectorXd scores;     // N: z_i^2 >= 0; empty = no calibration
  double prior_weight = 1.0;  // c > 0
  double bandwidth = 1.0;     // h > 0, a factor on the length scales
  bool enabled() const { return scores.size() > 0; }
};

struct VarianceCalibrationFit {
  VarianceCalibration calibration;
  double loo_log_likelihood = 0.0;           // at the chosen c (nats, constants dropped)
  double uncalibrated_log_likelihood = 0.0;  // with r = 1
};

class GaussianProcess {
 public:
  // Batches up to this size use the packed L^-1 for the variance; larger
  // ones Eigen's blocked TRSM, which amortises its packing over the columns.
  static constexpr Eigen::Index kPackedInverseMaxBatch = 32;

  // Conditions the GP with hyperparameters `h` on inputs (N x D) and
  // outputs (N). Throws std::invalid_argument on wrong sizes, non-finite data
  // or invalid hyperparameters; returns nullopt with `*error` set when the
  // covariance cannot be factorised even with jitter (cholesky.h).
  static std::optional<GaussianProcess> Create(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                               const GpHyperparameters& h, std::string* error);

  // Batched eq. 8-9 for the rows of `queries` (n x D, finite; not checked
  // here: the caller validates). One kernel block K_* (N x n), one
  // triangular solve for all n columns (for n <= kPackedInverseMaxBatch
  // without gradients, one pass over the packed L^-1 instead: triangular.h).
  // Variance is the predictive one (latent + noise), its latent part clamped
  // at >= 0.
  void Predict(const Eigen::MatrixXd& queries, bool want_gradient, GpPrediction& out) const;

  // Installs a calibration (scores of size N, finite, >= 0; prior_weight and
  // bandwidth finite and > 0) or, with empty scores, removes it. Throws
  // std::invalid_argument otherwise.
  void SetVarianceCalibration(VarianceCalibration calibration);
  const VarianceCalibration& variance_calibration() const { return calibration_; }
  // Computes the LOO scores and chooses c on a log grid 0.01 .. 1000 and h
  // in 1, 1/sqrt(2), .. 1/8; does not install it. O(N^3) (the diagonal of K_y^-1) and N^2 memory.
  VarianceCalibrationFit FitVarianceCalibration() const;

  const GpHyperparameters& hyperparameters() const { return h_; }
  Eigen::Index training_size() const { return u_.cols(); }
  Eigen::Index input_dim() const { return u_.rows(); }
  double jitter() const { return jitter_; }  // diagonal jitter the factorisation needed

 private:
  GaussianProcess() = default;
  void PredictWithTrsm(const Eigen::MatrixXd& us, const Eigen::MatrixXd& ks, bool want_gradient,
                       GpPrediction& out) const;
  Eigen::MatrixXd WeightedKernelGradient(const Eigen::MatrixXd& us, const Eigen::MatrixXd& w) const;
  void Calibrate(const Eigen::MatrixXd& us, bool want_gradient, GpPrediction& out) const;
  GpHyperparameters h_;
  Eigen::MatrixXd u_;         // D x N training inputs divided by the length scales
  Eigen::VectorXd u_sq_;      // N squared norms of the columns of u_
  Eigen::MatrixXd l_;         // N x N lower Cholesky factor of K + (sigma_n^2 + jitter) I
  PackedLowerInverse l_inverse_;  // L^-1, packed for small batches (N^2 / 2 doubles)
  Eigen::VectorXd alpha_;     // K_y^-1 (y - m)
  Eigen::VectorXd inv_len_;   // 1 / length scales
  double jitter_ = 0.0;
  VarianceCalibration calibration_;
  Eigen::MatrixXd u_calibration_;     // u_ / h, when calibrated
  Eigen::VectorXd u_calibration_sq_;  // its squared column norms
};

}  // namespace rockex::gp
