// Jittered Cholesky (see cholesky.h).
#include "gp/cholesky.h"

#include <cmath>

namespace rockex::gp {

CholeskyStatus FactorWithJitter(const Eigen::MatrixXd& covariance, Eigen::LLT<Eigen::MatrixXd>& llt) {
  CholeskyStatus status;
  if (covariance.rows() != covariance.cols() || covariance.rows() == 0) {
    status.error = "covariance matrix is empty or not square";
    return status;
  }
  if (!covariance.allFinite()) {
    status.error = "covariance matrix has non-finite entries";
    return status;
  }
  llt.compute(covariance);
  if (llt.info() == Eigen::Success) {
    status.ok = true;
    return status;
  }
  const double mean_diag = covariance.diagonal().mean();
  if (!(mean_diag > 0.0)) {
    status.error = "covariance matrix has a non-positive mean diagonal";
    return status;
  }
  Eigen::MatrixXd jittered = covariance;
  double added = 0.0;
  for (double rel = 1e-12; rel <= 1.0001e-6; rel *= 10.0) {
    const double jitter = rel * mean_diag;
    jittered.diagonal().array() += jitter - added;
    added = jitter;
    llt.compute(jittered);
    if (llt.info() == Eigen::Success) {
      status.ok = true;
      status.jitter = jitter;
      return status;
    }
  }
  status.error = "covariance matrix is not positive definite even with jitter 1e-6 x mean diagonal";
  return status;
}

}  // namespace rockex::gp
