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

// Evaluates the NLL of one training set at many hyperparameters, e.g. every
// step of a fit, in buffers kept across calls: K_y and a second N x N matrix
// that holds its Cholesky factor, then K_y^-1, then W (2 N^2 doubles, about
// 16 MB at N = 1000), so an evaluation allocates no N x N memory. Cost per
// call: N^3/3 flops for the factorisation, N^3/3 + N^3/3 more with the
// gradient (the explicit K_y^-1 of cholesky.h), O(N^2 D) for the rest.
// Not thread-safe: one evaluator per thread.
class NllEvaluator {
 public:
  // inputs: N x D, outputs: N (copied). Throws std::invalid_argument when
  // N == 0 or the sizes disagree.
  NllEvaluator(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs);

  // The NLL and, when asked, its gradient: see NegativeLogMarginalLikelihood.
  // Throws std::invalid_argument on invalid hyperparameters.
  NllResult Evaluate(const GpHyperparameters& h, bool want_gradient);

  Eigen::Index training_size() const { return inputs_.rows(); }
  Eigen::Index input_dim() const { return inputs_.cols(); }

 private:
  Eigen::MatrixXd inputs_;   // N x D
  Eigen::VectorXd outputs_;  // N
  Eigen::MatrixXd u_;        // D x N inputs divided by the length scales
  Eigen::MatrixXd u_rows_;   // N x D, u_ transposed: contiguous per input dimension
  Eigen::VectorXd u_sq_;     // N squared column norms of u_
  Eigen::MatrixXd k_;        // N x N: K_y = K + sigma_n^2 I (kept for the gradient)
  Eigen::MatrixXd work_;     // N x N lower triangle: L, then K_y^-1, then W
  Eigen::VectorXd residual_, alpha_, weights_;  // N each
};

// inputs: N x D, outputs: N. Throws std::invalid_argument on wrong sizes or
// invalid hyperparameters. O(N^3) (plus an explicit K_y^-1 for the gradient:
// dNLL/dtheta_k = -1/2 tr((alpha alpha^T - K_y^-1) dK_y/dtheta_k)). One
// NllEvaluator call: a loop over hyperparameters should keep an evaluator.
NllResult NegativeLogMarginalLikelihood(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                        const GpHyperparameters& h, bool want_gradient);

}  // namespace rockex::gp
