// Scaled (van der Merwe) sigma points and their weights, for the UKF.
//
// For an n-dimensional Gaussian N(x, P) with lambda = alpha^2 (n + kappa) - n:
//   chi_0 = x,  chi_i = x + [sqrt((n + lambda) P)]_i,  chi_{n+i} = x - [sqrt((n + lambda) P)]_i,
// i = 1..n, where sqrt is the LOWER Cholesky factor (its columns); weights
//   Wm_0 = lambda / (n + lambda),  Wc_0 = Wm_0 + (1 - alpha^2 + beta),
//   Wm_i = Wc_i = 1 / (2 (n + lambda)),  i = 1..2n.
#pragma once

#include <Eigen/Core>

#include "ukf/status.h"

namespace rockex::ukf {

struct SigmaPointParams {
  // Spread of the points around the mean: 1e-4 <= alpha <= 1. Small alpha
  // keeps points local (large negative Wm_0); alpha = 1 with kappa = 0 gives
  // non-negative weights, the safest choice for covariance positivity.
  double alpha = 1.0;
  // Prior knowledge of the distribution: beta = 2 is optimal for Gaussians.
  double beta = 2.0;
  // Secondary scaling: kappa >= 0 typically, 0 or 3 - n; n + kappa > 0 required.
  double kappa = 0.0;
};

struct SigmaWeights {
  Eigen::VectorXd mean;        // Wm, 2n+1
  Eigen::VectorXd covariance;  // Wc, 2n+1
  double gamma = 0.0;          // sqrt(n + lambda)
};

// Throws std::invalid_argument if n < 1, alpha outside [1e-4, 1], any
// parameter non-finite, or n + kappa <= 0.
SigmaWeights MakeSigmaWeights(int n, const SigmaPointParams& params);

// Fills `points` (n x (2n+1)) from mean and covariance (n x n, symmetric).
// Returns kCholeskyFailed if the covariance is not positive definite and
// leaves `points` unspecified. Precondition: sizes agree (checked by the filter).
FilterStatus GenerateSigmaPoints(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance,
                                 const SigmaWeights& weights, Eigen::MatrixXd& points);

}  // namespace rockex::ukf
