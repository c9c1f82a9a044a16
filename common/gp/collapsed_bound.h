// The collapsed variational bound of a sparse GP (Titsias 2009) and its
// analytic gradient in the log hyperparameters and the inducing inputs:
// what the sparse fit maximises.
#pragma once

#include <Eigen/Core>
#include <string>

#include "gp/kernel.h"

namespace rockex::gp {

struct BoundResult {
  bool ok = false;
  // F <= log p(y | X, gamma), nats (sparse_gaussian_process.h gives F in
  // symbols); F = log p(y) when Z = X (to the jitter).
  double value = 0.0;
  // When asked for and ok: dF / d theta, theta = [log l_1 .. log l_D,
  // log sigma_f^2, log sigma_n^2] (marginal_likelihood.h order), and
  // dF / dZ (M x D, in the units of the inputs).
  Eigen::VectorXd hyperparameter_gradient;
  Eigen::MatrixXd inducing_gradient;
  double jitter = 0.0;  // Kuu's diagonal jitter
  std::string error;    // when !ok: Kuu does not factorise
};

// Evaluates F for one training set at many (hyperparameters, Z), keeping
// its M x N buffers (Kuf, A and the gradient weights) across calls. Cost per
// call O(N M^2 + M^3) flops (about 2 N M^2 for the value, 6 N M^2 with the
// gradient) and O(N M D) for the kernel derivatives; 3 M N doubles of
// memory (about 120 MB at N = 20000, M = 256).
//
// The gradient, with K = Kuu, U = Kuf, s = sigma_n^2, P = K + U U^T / s,
// v = P^-1 U r / s (= alpha of the predictor), follows from
// dF = tr(G_K dK) + tr(G_U^T dU) + g_s ds - N d sigma_f^2 / (2 s):
//   G_K = 1/2 (K^-1 - P^-1 - v v^T - K^-1 U U^T K^-1 / s),
//   G_U = ((K^-1 - P^-1) U + v (r - U^T v)^T) / s,
//   s g_s = 1/2 (-N + |r - U^T v|^2 / s + M - tr B^-1 + N sigma_f^2 / s - tr(A A^T)),
// through dk/dlog l_d = k (x_d - z_d)^2 / l_d^2, dk/dlog sigma_f^2 = k (the
// jitter is proportional to sigma_f^2) and dk(x, z)/dz_d = k (x_d - z_d) / l_d^2.
class CollapsedBoundEvaluator {
 public:
  // inputs: N x D (N >= 1), outputs: N. Throws std::invalid_argument on
  // wrong sizes or non-finite values.
  CollapsedBoundEvaluator(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs);
  // inducing: M x D (M >= 1, finite). Throws std::invalid_argument on wrong
  // sizes, non-finite Z or invalid hyperparameters; a numerical failure is
  // a !ok result.
  BoundResult Evaluate(const GpHyperparameters& h, const Eigen::MatrixXd& inducing, bool want_gradient);

  Eigen::Index training_size() const { return inputs_.rows(); }
  Eigen::Index input_dim() const { return inputs_.cols(); }

 private:
  Eigen::MatrixXd inputs_;   // N x D
  Eigen::VectorXd outputs_;  // N
  Eigen::MatrixXd kuf_;      // M x N
  Eigen::MatrixXd a_;        // M x N: A, then (I - B^-1) A
  Eigen::MatrixXd g_u_;      // M x N: G_U o Kuf
};

}  // namespace rockex::gp
