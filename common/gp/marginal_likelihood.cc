// NLL and gradient (see marginal_likelihood.h).
#include "gp/marginal_likelihood.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "gp/cholesky.h"

namespace rockex::gp {

Eigen::VectorXd ToLogHyperparameters(const GpHyperparameters& h) {
  const Eigen::Index d = h.length_scales.size();
  Eigen::VectorXd theta(d + 2);
  theta.head(d) = h.length_scales.array().log();
  theta[d] = std::log(h.signal_variance);
  theta[d + 1] = std::log(h.noise_variance);
  return theta;
}

GpHyperparameters FromLogHyperparameters(const Eigen::VectorXd& theta, double prior_mean) {
  if (theta.size() < 3) throw std::invalid_argument("log hyperparameter vector too short");
  const Eigen::Index d = theta.size() - 2;
  GpHyperparameters h;
  h.length_scales = theta.head(d).array().exp();
  h.signal_variance = std::exp(theta[d]);
  h.noise_variance = std::exp(theta[d + 1]);
  h.prior_mean = prior_mean;
  return h;
}

NllResult NegativeLogMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                        const GpHyperparameters& h, bool want_gradient) {
  const Eigen::Index n = inputs.rows();
  const Eigen::Index dim = inputs.cols();
  if (n == 0 || outputs.size() != n) throw std::invalid_argument("NLL: need N >= 1 inputs and N outputs");
  ValidateHyperparameters(h, dim);

  NllResult result;
  const Eigen::MatrixXd u = ScaledColumns(inputs, h.length_scales);  // D x N
  const Eigen::VectorXd u_sq = u.colwise().squaredNorm().transpose();
  Eigen::MatrixXd k = ScaledKernelMatrix(u, u_sq, u, u_sq, h.signal_variance);
  k.diagonal().array() = h.signal_variance + h.noise_variance;

  Eigen::LLT<Eigen::MatrixXd> llt;
  const CholeskyStatus chol = FactorWithJitter(k, llt);
  if (!chol.ok) {
    result.error = chol.error;
    return result;
  }
  result.jitter = chol.jitter;
  k.resize(0, 0);  // K itself is not needed again: the gradient recomputes its entries

  const Eigen::VectorXd r = outputs.array() - h.prior_mean;
  const Eigen::VectorXd alpha = llt.solve(r);
  const double log_det_half = llt.matrixLLT().diagonal().array().log().sum();
  result.value = 0.5 * r.dot(alpha) + log_det_half + 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (!std::isfinite(result.value)) {
    result.error = "NLL is not finite";
    return result;
  }
  result.ok = true;
  if (!want_gradient) return result;

  // W = alpha alpha^T - K_y^-1; only its lower triangle is used.
  Eigen::MatrixXd w = InverseFromCholesky(llt.matrixLLT());
  w.triangularView<Eigen::Lower>() = alpha * alpha.transpose() - w;

  // dK/dlog l_d = K_f .* (u_id - u_jd)^2, dK/dlog sf2 = K_f, dK/dlog sn2 = sn2 I.
  Eigen::VectorXd g_len = Eigen::VectorXd::Zero(dim);
  double g_sf = 0.0;
  Eigen::VectorXd diff2(dim);
  for (Eigen::Index j = 0; j < n; ++j) {
    const auto uj = u.col(j);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      diff2 = (u.col(i) - uj).array().square();
      const double kf = h.signal_variance * std::exp(-0.5 * diff2.sum());
      const double wk = w(i, j) * kf;  // counted twice: (i, j) and (j, i)
      g_sf += wk;
      g_len += wk * diff2;
    }
  }
  const double trace_w = w.diagonal().sum();
  result.gradient.resize(dim + 2);
  result.gradient.head(dim) = -g_len;  // -1/2 * 2 (symmetric pairs); the diagonal has zero distance
  result.gradient[dim] = -(g_sf + 0.5 * h.signal_variance * trace_w);
  result.gradient[dim + 1] = -0.5 * h.noise_variance * trace_w;
  return result;
}

}  // namespace rockex::gp
