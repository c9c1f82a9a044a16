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

  const GpHyperparameters& hyperparameters() const { return h_; }
  Eigen::Index training_size() const { return u_.cols(); }
  Eigen::Index input_dim() const { return u_.rows(); }
  double jitter() const { return jitter_; }  // diagonal jitter the factorisation needed

 private:
  GaussianProcess() = default;
  GpHyperparameters h_;
  Eigen::MatrixXd u_;         // D x N training inputs divided by the length scales
  Eigen::VectorXd u_sq_;      // N squared norms of the columns of u_
  Eigen::MatrixXd l_;         // N x N lower Cholesky factor of K + (sigma_n^2 + jitter) I
  PackedLowerInverse l_inverse_;  // L^-1, packed for small batches (N^2 / 2 doubles)
  Eigen::VectorXd alpha_;     // K_y^-1 (y - m)
  Eigen::VectorXd inv_len_;   // 1 / length scales
  double jitter_ = 0.0;
};

}  // namespace rockex::gp
