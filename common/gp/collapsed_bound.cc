// Collapsed bound and gradient (see collapsed_bound.h).
#include "gp/collapsed_bound.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "gp/cholesky.h"
#include "gp/sparse_gaussian_process.h"

namespace rockex::gp {

CollapsedBoundEvaluator::CollapsedBoundEvaluator(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs)
    : inputs_(inputs), outputs_(outputs) {
  if (inputs.rows() == 0 || inputs.cols() == 0 || outputs.size() != inputs.rows()) {
    throw std::invalid_argument("collapsed bound: need N >= 1 inputs (N x D) and N outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("collapsed bound: training data has non-finite values");
  }
}

BoundResult CollapsedBoundEvaluator::Evaluate(const GpHyperparameters& h, const Eigen::MatrixXd& inducing,
                                              bool want_gradient) {
  const Eigen::Index n = inputs_.rows();
  const Eigen::Index dim = inputs_.cols();
  const Eigen::Index m = inducing.rows();
  if (m < 1 || inducing.cols() != dim) {
    throw std::invalid_argument("collapsed bound: need M >= 1 inducing inputs of width " + std::to_string(dim));
  }
  if (!inducing.allFinite()) throw std::invalid_argument("collapsed bound: inducing inputs are not finite");
  ValidateHyperparameters(h, dim);
  BoundResult result;

  const double s = h.noise_variance;
  const double sigma = std::sqrt(s);
  const double sf2 = h.signal_variance;
  const Eigen::MatrixXd u = ScaledColumns(inputs_, h.length_scales);  // D x N
  const Eigen::VectorXd u_sq = u.colwise().squaredNorm().transpose();
  const Eigen::MatrixXd v = ScaledColumns(inducing, h.length_scales);  // D x M
  const Eigen::VectorXd v_sq = v.colwise().squaredNorm().transpose();
  Eigen::MatrixXd kuu, l_uu;
  const CholeskyStatus chol = FactorInducingCovariance(v, v_sq, sf2, kuu, l_uu);
  if (!chol.ok) {
    result.error = "inducing covariance: " + chol.error;
    return result;
  }
  result.jitter = kInducingJitter * sf2 + chol.jitter;

  kuf_.resize(m, n);
  ScaledKernelMatrixInto(v, v_sq, u, u_sq, sf2, kuf_);
  a_ = kuf_;
  l_uu.triangularView<Eigen::Lower>().solveInPlace(a_);
  a_ /= sigma;  // A = L_uu^-1 Kuf / sigma
  Eigen::MatrixXd b = Eigen::MatrixXd::Identity(m, m);
  b.selfadjointView<Eigen::Lower>().rankUpdate(a_);
  b.triangularView<Eigen::StrictlyUpper>() = b.transpose();
  Eigen::LLT<Eigen::MatrixXd> l_b;
  const CholeskyStatus chol_b = FactorWithJitter(b, l_b);
  if (!chol_b.ok) {
    result.error = "I + A A^T: " + chol_b.error;
    return result;
  }
  const Eigen::VectorXd r = outputs_.array() - h.prior_mean;
  const Eigen::VectorXd c = l_b.matrixL().solve(a_ * r) / sigma;
  const double trace_aat = a_.squaredNorm();
  const double nd = static_cast<double>(n);
  const double log_det_half = l_b.matrixLLT().diagonal().array().log().sum();
  result.value = -0.5 * nd * std::log(2.0 * std::numbers::pi) - log_det_half - 0.5 * nd * std::log(s) -
                 0.5 * r.squaredNorm() / s + 0.5 * c.squaredNorm() - 0.5 * nd * sf2 / s + 0.5 * trace_aat;
  if (!std::isfinite(result.value)) {
    result.error = "collapsed bound is not finite";
    return result;
  }
  result.ok = true;
  if (!want_gradient) return result;

  // v = L_uu^-T L_B^-T c; L_uu^-1 explicitly (M^3 / 3): it appears on both sides of G_K.
  Eigen::VectorXd alpha = l_b.matrixU().solve(c);
  l_uu.transpose().triangularView<Eigen::Upper>().solveInPlace(alpha);
  Eigen::MatrixXd l_inv = l_uu;
  InvertLowerTriangularInPlace(l_inv);  // strict upper stays zero
  const Eigen::MatrixXd b_inv = l_b.solve(Eigen::MatrixXd::Identity(m, m));
  const Eigen::VectorXd resid = r - kuf_.transpose() * alpha;  // r - U^T v

  // G_K o K, with K^-1 - P^-1 - K^-1 U U^T K^-1 / s = L^-T (2 I - B - B^-1) L^-1.
  Eigen::MatrixXd mid = -b - b_inv;
  mid.diagonal().array() += 2.0;
  Eigen::MatrixXd w_k = 0.5 * (l_inv.transpose() * mid * l_inv);
  w_k.noalias() -= 0.5 * alpha * alpha.transpose();
  w_k.array() *= kuu.array();

  // G_U o Kuf, with (K^-1 - P^-1) U / s = L^-T (I - B^-1) A / sigma.
  g_u_.noalias() = b_inv * a_;
  a_ -= g_u_;
  g_u_.noalias() = l_inv.transpose().triangularView<Eigen::Upper>() * a_;
  g_u_ /= sigma;
  g_u_.noalias() += (alpha / s) * resid.transpose();
  g_u_.array() *= kuf_.array();

  const double s_gs =
      0.5 * (-nd + resid.squaredNorm() / s + static_cast<double>(m) - b_inv.trace() + nd * sf2 / s - trace_aat);

  // Distances through the expansion |a - b|^2 = |a|^2 + |b|^2 - 2 a.b, per input dimension.
  const Eigen::VectorXd row_u = g_u_.rowwise().sum();      // M
  const Eigen::VectorXd col_u = g_u_.colwise().sum();      // N
  const Eigen::MatrixXd wu_u = g_u_ * u.transpose();       // M x D
  const Eigen::VectorXd row_k = w_k.rowwise().sum();       // M
  const Eigen::MatrixXd wk_v = w_k * v.transpose();        // M x D
  result.hyperparameter_gradient.resize(dim + 2);
  result.inducing_gradient.resize(m, dim);
  for (Eigen::Index d = 0; d < dim; ++d) {
    const auto ud = u.row(d).transpose().array();
    const auto vd = v.row(d).transpose().array();
    const double from_u = (col_u.array() * ud.square()).sum() + (row_u.array() * vd.square()).sum() -
                          2.0 * (vd * wu_u.col(d).array()).sum();
    const double from_k = 2.0 * ((row_k.array() * vd.square()).sum() - (vd * wk_v.col(d).array()).sum());
    result.hyperparameter_gradient[d] = from_u + from_k;
    result.inducing_gradient.col(d) =
        ((wu_u.col(d).array() - row_u.array() * vd) + 2.0 * (wk_v.col(d).array() - row_k.array() * vd)) /
        h.length_scales[d];
  }
  result.hyperparameter_gradient[dim] = w_k.sum() + g_u_.sum() - 0.5 * nd * sf2 / s;
  result.hyperparameter_gradient[dim + 1] = s_gs;
  return result;
}

}  // namespace rockex::gp
