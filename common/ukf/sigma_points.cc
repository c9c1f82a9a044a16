// Scaled sigma points and weights.
#include "ukf/sigma_points.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace rockex::ukf {

SigmaWeights MakeSigmaWeights(int n, const SigmaPointParams& p) {
  if (n < 1) throw std::invalid_argument("MakeSigmaWeights: state dimension must be >= 1");
  if (!std::isfinite(p.alpha) || !std::isfinite(p.beta) || !std::isfinite(p.kappa)) {
    throw std::invalid_argument("MakeSigmaWeights: non-finite sigma-point parameter");
  }
  if (p.alpha < 1e-4 || p.alpha > 1.0) {
    throw std::invalid_argument("MakeSigmaWeights: alpha must be in [1e-4, 1]");
  }
  if (n + p.kappa <= 0.0) throw std::invalid_argument("MakeSigmaWeights: n + kappa must be > 0");
  const double lambda = p.alpha * p.alpha * (n + p.kappa) - n;
  const double n_plus_lambda = n + lambda;
  SigmaWeights w;
  w.mean = Eigen::VectorXd::Constant(2 * n + 1, 0.5 / n_plus_lambda);
  w.covariance = w.mean;
  w.mean(0) = lambda / n_plus_lambda;
  w.covariance(0) = w.mean(0) + (1.0 - p.alpha * p.alpha + p.beta);
  w.gamma = std::sqrt(n_plus_lambda);
  return w;
}

FilterStatus GenerateSigmaPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance,
                                 const SigmaWeights& weights, Eigen::MatrixXd& points) {
  const Eigen::Index n = mean.size();
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) {
    return FilterStatus::Fail(FilterError::kCholeskyFailed,
                              "covariance is not positive definite (Cholesky failed)");
  }
  const Eigen::MatrixXd offsets = weights.gamma * llt.matrixL().toDenseMatrix();
  if (!offsets.allFinite()) {
    return FilterStatus::Fail(FilterError::kCholeskyFailed, "Cholesky factor is not finite");
  }
  points.resize(n, 2 * n + 1);
  points.col(0) = mean;
  points.middleCols(1, n) = offsets.colwise() + mean;
  points.middleCols(n + 1, n) = (-offsets).colwise() + mean;
  return FilterStatus::Ok();
}

}  // namespace rockex::ukf
