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

NllEvaluator::NllEvaluator(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs)
    : inputs_(inputs), outputs_(outputs) {
  const Eigen::Index n = inputs.rows();
  if (n == 0 || outputs.size() != n) throw std::invalid_argument("NLL: need N >= 1 inputs and N outputs");
  k_.resize(n, n);
  work_.resize(n, n);
}

NllResult NllEvaluator::Evaluate(const GpHyperparameters& h, bool want_gradient) {
  const Eigen::Index n = inputs_.rows();
  const Eigen::Index dim = inputs_.cols();
  ValidateHyperparameters(h, dim);

  NllResult result;
  u_ = (inputs_.transpose().array().colwise() / h.length_scales.array()).matrix();  // as ScaledColumns
  u_sq_ = u_.colwise().squaredNorm().transpose();
  ScaledKernelMatrixInto(u_, u_sq_, u_, u_sq_, h.signal_variance, k_);
  k_.diagonal().array() = h.signal_variance + h.noise_variance;

  const CholeskyStatus chol = FactorWithJitterInPlace(k_, work_);
  if (!chol.ok) {
    result.error = chol.error;
    return result;
  }
  result.jitter = chol.jitter;

  // alpha = K_y^-1 r = L^-T L^-1 r (as Eigen's LLT::solve does it).
  residual_ = outputs_.array() - h.prior_mean;
  alpha_ = residual_;
  work_.triangularView<Eigen::Lower>().solveInPlace(alpha_);
  work_.triangularView<Eigen::Lower>().adjoint().solveInPlace(alpha_);
  const double log_det_half = work_.diagonal().array().log().sum();
  result.value =
      0.5 * residual_.dot(alpha_) + log_det_half + 0.5 * static_cast<double>(n) * std::log(2.0 * std::numbers::pi);
  if (!std::isfinite(result.value)) {
    result.error = "NLL is not finite";
    return result;
  }
  result.ok = true;
  if (!want_gradient) return result;

  // W = alpha alpha^T - K_y^-1, lower triangle, one column at a time (no
  // N x N outer-product temporary).
  InverseFromCholeskyInPlace(work_);
  for (Eigen::Index j = 0; j < n; ++j) {
    auto w_col = work_.col(j).tail(n - j);
    w_col = alpha_.tail(n - j) * alpha_[j] - w_col;
  }

  // dK/dlog l_d = K_f .* (u_id - u_jd)^2, dK/dlog sf2 = K_f, dK/dlog sn2 = sn2 I.
  // Off the diagonal K_y = K_f, so the stored kernel values serve; each pair
  // i > j is counted twice ((i, j) and (j, i)), cancelling the 1/2.
  u_rows_ = u_.transpose();
  weights_.resize(n);
  Eigen::VectorXd g_len = Eigen::VectorXd::Zero(dim);
  double g_sf = 0.0;
  for (Eigen::Index j = 0; j + 1 < n; ++j) {
    const Eigen::Index len = n - j - 1;
    auto wk = weights_.head(len);
    wk = work_.col(j).tail(len).cwiseProduct(k_.col(j).tail(len));
    g_sf += wk.sum();
    for (Eigen::Index d = 0; d < dim; ++d) {
      g_len[d] += (wk.array() * (u_rows_.col(d).tail(len).array() - u_rows_(j, d)).square()).sum();
    }
  }
  const double trace_w = work_.diagonal().sum();
  result.gradient.resize(dim + 2);
  result.gradient.head(dim) = -g_len;  // the diagonal has zero distance
  result.gradient[dim] = -(g_sf + 0.5 * h.signal_variance * trace_w);
  result.gradient[dim + 1] = -0.5 * h.noise_variance * trace_w;
  return result;
}

NllResult NegativeLogMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                        const GpHyperparameters& h, bool want_gradient) {
  if (inputs.rows() == 0 || outputs.size() != inputs.rows()) {
    throw std::invalid_argument("NLL: need N >= 1 inputs and N outputs");
  }
  ValidateHyperparameters(h, inputs.cols());  // before allocating 2 N^2 doubles
  NllEvaluator evaluator(inputs, outputs);
  return evaluator.Evaluate(h, want_gradient);
}

}  // namespace rockex::gp
