// Sparse variational GP (see sparse_gaussian_process.h).
#include "gp/sparse_gaussian_process.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rockex::gp {
namespace {

constexpr Eigen::Index kRowBlock = 2048;  // rows of Kuf formed at once: M x 2048 doubles, not M x N

}  // namespace

CholeskyStatus FactorInducingCovariance(const Eigen::MatrixXd& v, const Eigen::VectorXd& v_sq, double signal_variance,
                                        Eigen::MatrixXd& kuu, Eigen::MatrixXd& factor) {
  kuu = ScaledKernelMatrix(v, v_sq, v, v_sq, signal_variance);
  kuu.diagonal().setConstant(signal_variance * (1.0 + kInducingJitter));
  factor.resize(kuu.rows(), kuu.cols());
  const CholeskyStatus status = FactorWithJitterInPlace(kuu, factor);
  if (status.ok) {
    kuu.diagonal().array() += status.jitter;
    factor.triangularView<Eigen::StrictlyUpper>().setZero();
  }
  return status;
}

std::optional<SparseGaussianProcess> SparseGaussianProcess::Create(const Eigen::MatrixXd& inputs,
                                                                   const Eigen::VectorXd& outputs,
                                                                   const Eigen::MatrixXd& inducing_inputs,
                                                                   const GpHyperparameters& h, std::string* error) {
  const Eigen::Index dim = inducing_inputs.cols();
  if (inducing_inputs.rows() < 1 || dim < 1) {
    throw std::invalid_argument("SparseGaussianProcess: need M >= 1 inducing inputs (M x D)");
  }
  if (inputs.cols() != dim || outputs.size() != inputs.rows()) {
    throw std::invalid_argument("SparseGaussianProcess: need N x " + std::to_string(dim) + " inputs and N outputs, got " +
                                std::to_string(inputs.rows()) + " x " + std::to_string(inputs.cols()) + " and " +
                                std::to_string(outputs.size()));
  }
  if (!inputs.allFinite() || !outputs.allFinite() || !inducing_inputs.allFinite()) {
    throw std::invalid_argument("SparseGaussianProcess: training data or inducing inputs have non-finite values");
  }
  ValidateHyperparameters(h, dim);

  SparseGaussianProcess gp;
  gp.h_ = h;
  gp.z_ = inducing_inputs;
  gp.inv_len_ = h.length_scales.cwiseInverse();
  gp.v_ = ScaledColumns(inducing_inputs, h.length_scales);
  gp.v_sq_ = gp.v_.colwise().squaredNorm().transpose();
  Eigen::MatrixXd kuu;
  const CholeskyStatus chol = FactorInducingCovariance(gp.v_, gp.v_sq_, h.signal_variance, kuu, gp.l_uu_);
  if (!chol.ok) {
    if (error != nullptr) *error = "inducing covariance: " + chol.error;
    return std::nullopt;
  }
  gp.jitter_ = kInducingJitter * h.signal_variance + chol.jitter;

  // B = I + sum over row blocks of A_b A_b^T, then one factorisation: the batch refit.
  const Eigen::Index m = inducing_inputs.rows();
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(m, m);
  gp.ar_ = Eigen::VectorXd::Zero(m);
  for (Eigen::Index start = 0; start < inputs.rows(); start += kRowBlock) {
    const Eigen::Index rows = std::min(kRowBlock, inputs.rows() - start);
    const Eigen::MatrixXd a = gp.ScaledA(inputs.middleRows(start, rows));
    const Eigen::VectorXd r = outputs.segment(start, rows).array() - h.prior_mean;
    b.selfadjointView<Eigen::Lower>().rankUpdate(a);
    gp.ar_.noalias() += a * r;
    gp.rr_ += r.squaredNorm();
    gp.trace_aat_ += a.squaredNorm();
  }
  gp.n_ = inputs.rows();
  b.diagonal().array() += 1.0;
  const CholeskyStatus chol_b = FactorWithJitter(b, gp.b_);  // B >= I: fails only on non-finite entries
  if (!chol_b.ok) {
    if (error != nullptr) *error = "I + A A^T: " + chol_b.error;
    return std::nullopt;
  }
  gp.Refresh();
  gp.packed_uu_ = PackedLowerInverse(gp.l_uu_);
  gp.PreparePrediction();
  return gp;
}

void SparseGaussianProcess::PreparePrediction() {
  Eigen::MatrixXd l_b = b_.matrixL();
  const Eigen::MatrixXd product = l_uu_.triangularView<Eigen::Lower>() * l_b;  // lower triangular
  packed_uu_b_ = PackedLowerInverse(product);
}

std::size_t SparseGaussianProcess::state_bytes() const {
  const auto doubles = [](const auto& m) { return static_cast<std::size_t>(m.size()) * sizeof(double); };
  return doubles(z_) + doubles(v_) + doubles(v_sq_) + doubles(inv_len_) + doubles(l_uu_) + doubles(b_.matrixLLT()) +
         doubles(ar_) + doubles(alpha_) + packed_uu_.bytes() + packed_uu_b_.bytes();
}

Eigen::MatrixXd SparseGaussianProcess::ScaledA(const Eigen::MatrixXd& inputs) const {
  const Eigen::MatrixXd u = ScaledColumns(inputs, h_.length_scales);
  Eigen::MatrixXd a = ScaledKernelMatrix(v_, v_sq_, u, u.colwise().squaredNorm().transpose(), h_.signal_variance);
  l_uu_.triangularView<Eigen::Lower>().solveInPlace(a);
  a /= std::sqrt(h_.noise_variance);
  return a;
}

void SparseGaussianProcess::AddRows(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs) {
  if (inputs.cols() != input_dim() || outputs.size() != inputs.rows()) {
    throw std::invalid_argument("SparseGaussianProcess::AddRows: need K x " + std::to_string(input_dim()) +
                                " inputs and K outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("SparseGaussianProcess::AddRows: rows have non-finite values");
  }
  if (inputs.rows() == 0) return;
  const Eigen::MatrixXd a = ScaledA(inputs);  // O(K M^2)
  const Eigen::VectorXd r = outputs.array() - h_.prior_mean;
  for (Eigen::Index k = 0; k < a.cols(); ++k) b_.rankUpdate(a.col(k), 1.0);  // O(M^2) each; B only grows
  ar_.noalias() += a * r;
  rr_ += r.squaredNorm();
  trace_aat_ += a.squaredNorm();
  n_ += inputs.rows();
  Refresh();
  packed_uu_b_ = PackedLowerInverse();  // L_B changed: the solves until PreparePrediction
}

void SparseGaussianProcess::Refresh() {
  const double sigma = std::sqrt(h_.noise_variance);
  alpha_ = b_.matrixL().solve(ar_) / sigma;                    // c
  b_.matrixU().solveInPlace(alpha_);                            // L_B^-T c
  l_uu_.transpose().triangularView<Eigen::Upper>().solveInPlace(alpha_);  // L_uu^-T L_B^-T c
}

double SparseGaussianProcess::bound() const {
  const double s = h_.noise_variance;
  const double n = static_cast<double>(n_);
  const Eigen::VectorXd c = b_.matrixL().solve(ar_) / std::sqrt(s);
  const double log_det_half = b_.matrixLLT().diagonal().array().log().sum();
  return -0.5 * n * std::log(2.0 * std::numbers::pi) - log_det_half - 0.5 * n * std::log(s) - 0.5 * rr_ / s +
         0.5 * c.squaredNorm() - 0.5 * n * h_.signal_variance / s + 0.5 * trace_aat_;
}

void SparseGaussianProcess::Predict(const Eigen::MatrixXd& queries, bool want_gradient, GpPrediction& out) const {
  const Eigen::MatrixXd us = (queries.transpose().array().colwise() * inv_len_.array()).matrix();  // D x n
  const Eigen::VectorXd us_sq = us.colwise().squaredNorm().transpose();
  const Eigen::MatrixXd ks = ScaledKernelMatrix(v_, v_sq_, us, us_sq, h_.signal_variance);  // M x n
  out.mean = (ks.transpose() * alpha_).array() + h_.prior_mean;
  if (!want_gradient && queries.rows() <= kPackedInverseMaxBatch && prediction_prepared()) {
    Eigen::VectorXd s1, s2;
    packed_uu_.ColumnSquaredNorms(ks, s1);    // |L_uu^-1 k_*|^2
    packed_uu_b_.ColumnSquaredNorms(ks, s2);  // |L_B^-1 L_uu^-1 k_*|^2
    out.variance = (h_.signal_variance - s1.array() + s2.array()).max(0.0) + h_.noise_variance;
    return;
  }
  Eigen::MatrixXd t1 = ks;
  l_uu_.triangularView<Eigen::Lower>().solveInPlace(t1);  // L_uu^-1 k_*
  Eigen::MatrixXd t2 = t1;
  b_.matrixL().solveInPlace(t2);  // L_B^-1 L_uu^-1 k_*
  const Eigen::ArrayXd latent = (h_.signal_variance - t1.colwise().squaredNorm().transpose().array() +
                                 t2.colwise().squaredNorm().transpose().array())
                                    .max(0.0);
  out.variance = latent + h_.noise_variance;
  if (!want_gradient) return;

  // mean = m + sum_j alpha_j k_j; variance = sf^2 - k^T Q k + sn^2 with
  // Q = Kuu^-1 - (Kuu + Kuf Kfu / sigma^2)^-1, Q k = L_uu^-T (t1 - L_B^-T t2).
  const Eigen::MatrixXd weighted_alpha = ks.array().colwise() * alpha_.array();
  out.mean_gradient = WeightedKernelInputGradient(v_, inv_len_, us, weighted_alpha);
  b_.matrixU().solveInPlace(t2);
  Eigen::MatrixXd beta = t1 - t2;
  l_uu_.transpose().triangularView<Eigen::Upper>().solveInPlace(beta);
  const Eigen::MatrixXd weighted_beta = beta.array() * ks.array();
  out.variance_gradient = -2.0 * WeightedKernelInputGradient(v_, inv_len_, us, weighted_beta);
}

}  // namespace rockex::gp
