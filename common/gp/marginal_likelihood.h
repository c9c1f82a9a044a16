// Negative log marginal likelihood of one output's GP (paper eq. 11) and its
// analytic gradient in log hyperparameters.
#pragma once

#include <Eigen/Core>
#include <string>

#include "gp/kernel.h"

namespace rockex::gp {

// Number of optimised hyperparameters for D inputs, and their order in
// `theta` and in the gradient:
//   theta = [log l_1 .. log l_D, log sigma_f^2, log sigma_n^2].
// The prior mean is not optimised (it is held fixed by the caller).
inline Eigen::Index NumLogHyperparameters(Eigen::Index input_dim) { return input_dim + 2; }
Eigen::VectorXd ToLogHyperparameters(const GpHyperparameters& h);
// Inverse of ToLogHyperparameters; prior_mean is copied in.
GpHyperparameters FromLogHyperparameters(const Eigen::VectorXd& theta, double prior_mean);

struct NllResult {
  bool ok = false;
  // -log p(y | X, gamma) = 1/2 r^T K_y^-1 r + 1/2 log|K_y| + N/2 log(2 pi),
  // r = y - m, K_y = K + sigma_n^2 I; in nats for the raw outputs.
  double value = 0.0;
  Eigen::VectorXd gradient;  // d value / d theta, when asked for and ok
  double jitter = 0.0;       // diagonal jitter the factorisation needed
  std::string error;         // when !ok (factorisation failed)
};

// inputs: N x D, outputs: N. Throws std::invalid_argument on wrong sizes or
// invalid hyperparameters. O(N^3) (plus an explicit K_y^-1 for the gradient:
// dNLL/dtheta_k = -1/2 tr((alpha alpha^T - K_y^-1) dK_y/dtheta_k)).
NllResult NegativeLogMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                        const GpHyperparameters& h, bool want_gradient);

}  // namespace rockex::gp
