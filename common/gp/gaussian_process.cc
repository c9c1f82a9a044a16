// Conditioned single-output GP (see gaussian_process.h).
#include "gp/gaussian_process.h"

#include <Eigen/Cholesky>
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
    return;
  }
  Eigen::MatrixXd weighted_alpha;
  if (want_gradient) weighted_alpha = ks.array().colwise() * alpha_.array();
  Eigen::MatrixXd v = ks;
  l_.triangularView<Eigen::Lower>().solveInPlace(v);  // v = L^-1 K_*
  const Eigen::VectorXd latent = (h_.signal_variance - v.colwise().squaredNorm().transpose().array()).max(0.0);
  out.variance = latent.array() + h_.noise_variance;
  if (!want_gradient) return;

  // d mean/d xi_d = -(1/l_d) sum_j alpha_j k_j (u*_d - u_jd)
  // d var /d xi_d = +(2/l_d) sum_j beta_j k_j (u*_d - u_jd), beta = K_y^-1 k_*
  const Eigen::VectorXd a = weighted_alpha.colwise().sum().transpose();  // n
  const Eigen::MatrixXd b = u_ * weighted_alpha;                          // D x n
  l_.transpose().triangularView<Eigen::Upper>().solveInPlace(v);         // v = beta = L^-T L^-1 K_*
  const Eigen::MatrixXd weighted_beta = v.array() * ks.array();
  const Eigen::VectorXd c = weighted_beta.colwise().sum().transpose();
  const Eigen::MatrixXd e = u_ * weighted_beta;
  out.mean_gradient = -(((us.array().rowwise() * a.transpose().array()) - b.array()).colwise() * inv_len_.array())
                           .matrix()
                           .transpose();
  out.variance_gradient =
      ((2.0 * ((us.array().rowwise() * c.transpose().array()) - e.array())).colwise() * inv_len_.array())
          .matrix()
          .transpose();
}

}  // namespace rockex::gp
