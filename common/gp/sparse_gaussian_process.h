// One output's sparse variational GP (Titsias 2009, the collapsed bound, as
// GPflow's SGPR): M inducing inputs Z summarise N training rows, so that a
// prediction costs O(M^2) per point instead of O(N^2), conditioning costs
// O(N M^2) instead of O(N^3), and new rows are absorbed in O(M^2) each.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <optional>
#include <string>

#include "gp/cholesky.h"
#include "gp/gaussian_process.h"
#include "gp/kernel.h"
#include "gp/triangular.h"

namespace rockex::gp {

// Kuu gets kInducingJitter * sigma_f^2 on its diagonal, always (inducing
// inputs close together make it singular to rounding); proportional to
// sigma_f^2 so that the bound stays a smooth function of the
// hyperparameters. FactorWithJitter adds more only when that is not enough.
inline constexpr double kInducingJitter = 1e-6;

// Kuu = k(Z, Z) + kInducingJitter sigma_f^2 I for the scaled inducing
// columns v (D x M, ScaledColumns) with squared norms v_sq, factorised into
// `factor` (lower triangle: L_uu). On success `kuu` holds the matrix that
// was factorised, escalated jitter included. The bound and the predictor
// build Kuu only through this.
CholeskyStatus FactorInducingCovariance(const Eigen::MatrixXd& v, const Eigen::VectorXd& v_sq, double signal_variance,
                                        Eigen::MatrixXd& kuu, Eigen::MatrixXd& factor);

// With Kuf = k(Z, X) (M x N), r = y - m, sigma^2 = sigma_n^2,
//   A = L_uu^-1 Kuf / sigma (M x N),   B = I + A A^T = L_B L_B^T,
//   c = L_B^-1 A r / sigma,
// the predictive distribution of q(f) at x* (k_* = k(Z, x*)) is
//   mean     = m + k_*^T alpha,  alpha = L_uu^-T L_B^-T c
//   variance = k(x*, x*) - |L_uu^-1 k_*|^2 + |L_B^-1 L_uu^-1 k_*|^2 + sigma_n^2,
// and the collapsed bound on log p(y) (Titsias eq. 9) is
//   F = -N/2 log(2 pi) - sum log diag L_B - N/2 log sigma^2 - |r|^2 / (2 sigma^2)
//       + |c|^2 / 2 - N sigma_f^2 / (2 sigma^2) + tr(A A^T) / 2.
// The conditioned state is B's factor and the sums A r, |r|^2, tr(A A^T),
// N: AddRows updates them exactly as a refit on all rows would compute them.
class SparseGaussianProcess {
 public:
  // Conditions on inputs (N x D) and outputs (N) with inducing inputs
  // (M x D, 1 <= M) and hyperparameters h (raw units). N = 0 is allowed
  // (the prior, for a model that learns from nothing). Throws
  // std::invalid_argument on wrong sizes, non-finite values or invalid
  // hyperparameters; returns nullopt with *error set when Kuu does not
  // factorise even with jitter. O(N M^2 + M^3).
  static std::optional<SparseGaussianProcess> Create(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                                     const Eigen::MatrixXd& inducing_inputs,
                                                     const GpHyperparameters& h, std::string* error);

  // Adds K rows (inputs K x D, outputs K, finite) with h and Z unchanged:
  // K rank-1 updates of L_B, O(K M^2 + M^2), independent of N. The result
  // equals Create on all rows up to rounding. Throws std::invalid_argument
  // on wrong sizes or non-finite values (and then changes nothing).
  // Predictions without gradients take the triangular solves (as with
  // gradients) until PreparePrediction() packs the fast path again.
  void AddRows(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs);
  // Packs (L_uu L_B)^-1 for the fast variance (Predict), O(M^3 / 3): about
  // 0.5 ms at M = 256. Create does it; after AddRows it is up to the caller.
  void PreparePrediction();
  bool prediction_prepared() const { return packed_uu_b_.size() == z_.rows(); }

  // The predictive mean and variance above (latent part clamped at >= 0)
  // for the rows of `queries` (n x D, finite; not checked here), with input
  // gradients when asked; O(n M^2). Same output as GaussianProcess::Predict.
  // Without gradients and for n <= kPackedInverseMaxBatch (when prepared),
  // |L_uu^-1 k_*|^2 and |L_B^-1 L_uu^-1 k_*|^2 = |(L_uu L_B)^-1 k_*|^2 come
  // from packed inverses (triangular.h), one sequential pass over each and
  // no per-call packing; otherwise from two triangular solves (TRSM).
  void Predict(const Eigen::MatrixXd& queries, bool want_gradient, GpPrediction& out) const;
  static constexpr Eigen::Index kPackedInverseMaxBatch = GaussianProcess::kPackedInverseMaxBatch;

  // Bytes of the state a prediction reads or AddRows updates (Z, the
  // factors, the packed inverses, the sums): what a served output holds.
  std::size_t state_bytes() const;

  double bound() const;  // F above for the rows conditioned on so far, nats (raw units)
  const GpHyperparameters& hyperparameters() const { return h_; }
  const Eigen::MatrixXd& inducing_inputs() const { return z_; }  // M x D, raw units
  Eigen::Index inducing_size() const { return z_.rows(); }
  Eigen::Index training_size() const { return n_; }
  Eigen::Index input_dim() const { return z_.cols(); }
  double jitter() const { return jitter_; }  // Kuu's diagonal jitter, kInducingJitter sigma_f^2 included

 private:
  SparseGaussianProcess() = default;
  Eigen::MatrixXd ScaledA(const Eigen::MatrixXd& inputs) const;  // A's columns for these rows (M x K)
  void Refresh();  // alpha_ from the sums and L_B

  GpHyperparameters h_;
  Eigen::MatrixXd z_;        // M x D inducing inputs, raw units
  Eigen::MatrixXd v_;        // D x M inducing inputs divided by the length scales
  Eigen::VectorXd v_sq_;     // M squared column norms of v_
  Eigen::VectorXd inv_len_;  // 1 / length scales
  Eigen::MatrixXd l_uu_;     // M x M lower Cholesky factor of Kuu
  Eigen::LLT<Eigen::MatrixXd> b_;  // L_B
  Eigen::VectorXd ar_;       // A r (M)
  double rr_ = 0.0;          // |r|^2
  double trace_aat_ = 0.0;   // tr(A A^T)
  Eigen::Index n_ = 0;
  Eigen::VectorXd alpha_;    // L_uu^-T L_B^-T c (M)
  double jitter_ = 0.0;
  PackedLowerInverse packed_uu_;    // L_uu^-1 (fixed with Z and h)
  PackedLowerInverse packed_uu_b_;  // (L_uu L_B)^-1; empty after AddRows until PreparePrediction
};

}  // namespace rockex::gp
