// Conditioned single-output GP (see gaussian_process.h).
#include "gp/gaussian_process.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gp/cholesky.h"
#include "gp/triangular.h"

namespace rockex::gp {

std::optional<GaussianProcess> GaussianProcess::Create(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                                       const GpHyperparameters& h, std::string* error) {
  if (inputs.rows() == 0 || outputs.size() != inputs.rows()) {
    throw std::invalid_argument("GaussianProcess: need N >= 1 training inputs and as many outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("GaussianProcess: training data has non-finite values");
  }
  ValidateHyperparameters(h, inputs.cols());

  GaussianProcess gp;
  gp.h_ = h;
  gp.inv_len_ = h.length_scales.cwiseInverse();
  gp.u_ = ScaledColumns(inputs, h.length_scales);
  gp.u_sq_ = gp.u_.colwise().squaredNorm().transpose();
  Eigen::MatrixXd k = ScaledKernelMatrix(gp.u_, gp.u_sq_, gp.u_, gp.u_sq_, h.signal_variance);
  k.diagonal().array() = h.signal_variance + h.noise_variance;
  Eigen::LLT<Eigen::MatrixXd> llt;
  const CholeskyStatus chol = FactorWithJitter(k, llt);
  if (!chol.ok) {
    if (error != nullptr) *error = chol.error;
    return std::nullopt;
  }
  gp.jitter_ = chol.jitter;
  gp.alpha_ = llt.solve((outputs.array() - h.prior_mean).matrix());
  gp.l_ = llt.matrixL();
  gp.l_inverse_ = PackedLowerInverse(gp.l_);
  return gp;
}

void GaussianProcess::Predict(const Eigen::MatrixXd& queries, bool want_gradient, GpPrediction& out) const {
  const Eigen::MatrixXd us = (queries.transpose().array().colwise() * inv_len_.array()).matrix();  // D x n
  const Eigen::VectorXd us_sq = us.colwise().squaredNorm().transpose();
  Eigen::MatrixXd ks = ScaledKernelMatrix(u_, u_sq_, us, us_sq, h_.signal_variance);  // N x n
  out.mean = (ks.transpose() * alpha_).array() + h_.prior_mean;

  if (!want_gradient && queries.rows() <= kPackedInverseMaxBatch) {
    // |L^-1 k_*|^2 from the packed L^-1: one sequential pass (triangular.h).
    Eigen::VectorXd quad;
    l_inverse_.ColumnSquaredNorms(ks, quad);
    out.variance = (h_.signal_variance - quad.array()).max(0.0) + h_.noise_variance;
  } else {
    PredictWithTrsm(us, ks, want_gradient, out);
  }
  if (calibration_.enabled()) Calibrate(us, want_gradient, out);
}

void GaussianProcess::PredictWithTrsm(const Eigen::MatrixXd& us, const Eigen::MatrixXd& ks, bool want_gradient,
                                      GpPrediction& out) const {
  Eigen::MatrixXd weighted_alpha;
  if (want_gradient) weighted_alpha = ks.array().colwise() * alpha_.array();
  Eigen::MatrixXd v = ks;
  l_.triangularView<Eigen::Lower>().solveInPlace(v);  // v = L^-1 K_*
  const Eigen::VectorXd latent = (h_.signal_variance - v.colwise().squaredNorm().transpose().array()).max(0.0);
  out.variance = latent.array() + h_.noise_variance;
  if (!want_gradient) return;

  // d mean/d xi_d = -(1/l_d) sum_j alpha_j k_j (u*_d - u_jd)
  // d var /d xi_d = +(2/l_d) sum_j beta_j k_j (u*_d - u_jd), beta = K_y^-1 k_*
  out.mean_gradient = WeightedKernelGradient(us, weighted_alpha);
  l_.transpose().triangularView<Eigen::Upper>().solveInPlace(v);  // v = beta = L^-T L^-1 K_*
  const Eigen::MatrixXd weighted_beta = v.array() * ks.array();
  out.variance_gradient = -2.0 * WeightedKernelGradient(us, weighted_beta);
}

Eigen::MatrixXd GaussianProcess::WeightedKernelGradient(const Eigen::MatrixXd& us, const Eigen::MatrixXd& w) const {
  return WeightedKernelInputGradient(u_, inv_len_, us, w);
}

void GaussianProcess::Calibrate(const Eigen::MatrixXd& us, bool want_gradient, GpPrediction& out) const {
  const double c = calibration_.prior_weight;
  const double inv_h2 = 1.0 / (calibration_.bandwidth * calibration_.bandwidth);
  // w = (ks / sigma_f^2)^(1/h^2), i.e. the unit kernel in the coordinates
  // u / h; num = c + w^T z^2, den = c + w^T 1, r = num / den.
  const Eigen::MatrixXd us_h = us / calibration_.bandwidth;
  const Eigen::MatrixXd w =
      ScaledKernelMatrix(u_calibration_, u_calibration_sq_, us_h, us_h.colwise().squaredNorm().transpose(), 1.0);
  const Eigen::ArrayXd num = c + (w.transpose() * calibration_.scores).array();
  const Eigen::ArrayXd den = c + w.colwise().sum().transpose().array();
  const Eigen::ArrayXd r = num / den;
  if (want_gradient) {
    // d w_i = (1/h^2) w_i d log k_i; d r = (d num - r d den) / den; d var' = r d var + var d r.
    const Eigen::MatrixXd weighted_scores = w.array().colwise() * calibration_.scores.array();
    const Eigen::MatrixXd dnum = inv_h2 * WeightedKernelGradient(us, weighted_scores);
    const Eigen::MatrixXd dden = inv_h2 * WeightedKernelGradient(us, w);
    const Eigen::MatrixXd dr = ((dnum.array() - dden.array().colwise() * r).colwise() / den).matrix();
    out.variance_gradient = ((out.variance_gradient.array().colwise() * r) +
                             (dr.array().colwise() * out.variance.array()))
                                .matrix();
  }
  out.variance = (out.variance.array() * r).matrix();
}

void GaussianProcess::SetVarianceCalibration(VarianceCalibration calibration) {
  if (calibration.enabled()) {
    if (calibration.scores.size() != training_size() || !calibration.scores.allFinite() ||
        (calibration.scores.array() < 0.0).any()) {
      throw std::invalid_argument("variance calibration: need N finite scores >= 0");
    }
    if (!std::isfinite(calibration.prior_weight) || !(calibration.prior_weight > 0.0) ||
        !std::isfinite(calibration.bandwidth) || !(calibration.bandwidth > 0.0)) {
      throw std::invalid_argument("variance calibration: prior weight and bandwidth must be finite and > 0");
    }
  }
  calibration_ = std::move(calibration);
  if (calibration_.enabled()) {
    u_calibration_ = u_ / calibration_.bandwidth;
    u_calibration_sq_ = u_calibration_.colwise().squaredNorm().transpose();
  } else {
    u_calibration_.resize(0, 0);
    u_calibration_sq_.resize(0);
  }
}

VarianceCalibrationFit GaussianProcess::FitVarianceCalibration() const {
  const Eigen::Index n = training_size();
  // LOO (Rasmussen & Williams eq. 5.12): residual alpha_i / [K^-1]_ii, variance 1 / [K^-1]_ii;
  // diag K^-1 from the L^-1 kept for prediction.
  const Eigen::VectorXd k_inv_diag = l_inverse_.InverseGramDiagonal();
  Eigen::VectorXd z2(n);
  for (Eigen::Index i = 0; i < n; ++i) z2[i] = alpha_[i] * alpha_[i] / k_inv_diag[i];
  Eigen::MatrixXd w1 = ScaledKernelMatrix(u_, u_sq_, u_, u_sq_, 1.0);
  w1.diagonal().setZero();  // leave point i out of its own local mean
  VarianceCalibrationFit fit;
  fit.uncalibrated_log_likelihood = -0.5 * z2.sum();
  fit.loo_log_likelihood = -std::numeric_limits<double>::infinity();
  for (double h = 1.0; h > 0.12; h /= std::sqrt(2.0)) {
    const Eigen::MatrixXd w = h == 1.0 ? w1 : Eigen::MatrixXd((w1.array().log() / (h * h)).exp());
    const Eigen::VectorXd wz = w * z2;
    const Eigen::VectorXd ws = w.rowwise().sum();
    for (double c = 0.01; c < 1001.0; c *= std::sqrt(10.0)) {
      const Eigen::ArrayXd r = (c + wz.array()) / (c + ws.array());
      const double ll = -0.5 * (r.log() + z2.array() / r).sum();
      if (ll > fit.loo_log_likelihood) {
        fit.loo_log_likelihood = ll;
        fit.calibration.prior_weight = c;
        fit.calibration.bandwidth = h;
      }
    }
  }
  fit.calibration.scores = std::move(z2);
  return fit;
}

}  // namespace rockex::gp
