// Shared set-up of the sparse GP tests: hyperparameters scaled to an
// output of the synthetic data, and the dense formulas of Titsias (2009)
// written out with explicit inverses as the reference.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <numbers>

#include "gp/kernel.h"
#include "gp/sparse_gaussian_process.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::gp::testing {

inline GpHyperparameters HypFor(const Eigen::VectorXd& y) {
  GpHyperparameters h;
  h.length_scales.resize(8);
  h.length_scales << 0.08, 0.05, 0.6, 1.2, 0.04, 1.3, 0.01, 0.2;
  h.signal_variance = (y.array() - y.mean()).square().mean();
  h.noise_variance = 0.05 * h.signal_variance;
  h.prior_mean = y.mean();
  return h;
}

// Kuu exactly as the model builds it (jitter kInducingJitter sigma_f^2).
inline Eigen::MatrixXd DenseKuu(const Eigen::MatrixXd& z, const GpHyperparameters& h) {
  Eigen::MatrixXd kuu = KernelMatrix(z, z, h);
  kuu.diagonal().array() += kInducingJitter * h.signal_variance;
  return kuu;
}

// F = log N(y; m, Qff + s I) - tr(Kff - Qff) / (2 s), Qff = Kfu Kuu^-1 Kuf.
inline double DenseBound(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& z,
                         const GpHyperparameters& h) {
  const Eigen::MatrixXd kuf = KernelMatrix(z, x, h);
  const Eigen::MatrixXd q = kuf.transpose() * DenseKuu(z, h).inverse() * kuf;
  Eigen::MatrixXd c = q;
  c.diagonal().array() += h.noise_variance;
  const Eigen::VectorXd r = y.array() - h.prior_mean;
  const double n = static_cast<double>(x.rows());
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(c);
  return -0.5 * r.dot(ldlt.solve(r)) - 0.5 * ldlt.vectorD().array().log().sum() -
         0.5 * n * std::log(2.0 * std::numbers::pi) - (n * h.signal_variance - q.trace()) / (2.0 * h.noise_variance);
}

// log p(y) of the exact GP.
inline double DenseLogLikelihood(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const GpHyperparameters& h) {
  Eigen::MatrixXd k = KernelMatrix(x, x, h);
  k.diagonal().array() += h.noise_variance;
  const Eigen::VectorXd r = y.array() - h.prior_mean;
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(k);
  return -0.5 * r.dot(ldlt.solve(r)) - 0.5 * ldlt.vectorD().array().log().sum() -
         0.5 * static_cast<double>(x.rows()) * std::log(2.0 * std::numbers::pi);
}

}  // namespace rockex::gp::testing
