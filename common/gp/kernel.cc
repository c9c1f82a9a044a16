// ARD squared-exponential kernel (eq. 10).
#include "gp/kernel.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rockex::gp {

void ValidateHyperparameters(const GpHyperparameters& h, Eigen::Index input_dim) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(h.signal_variance)) throw std::invalid_argument("GP signal variance must be finite and > 0");
  if (!positive(h.noise_variance)) throw std::invalid_argument("GP noise variance must be finite and > 0");
  if (!std::isfinite(h.prior_mean)) throw std::invalid_argument("GP prior mean must be finite");
  if (h.length_scales.size() != input_dim) {
    throw std::invalid_argument("GP has " + std::to_string(h.length_scales.size()) + " length scales, expected " +
                                std::to_string(input_dim));
  }
  for (Eigen::Index d = 0; d < input_dim; ++d) {
    if (!positive(h.length_scales[d])) {
      throw std::invalid_argument("GP length scale " + std::to_string(d) + " must be finite and > 0");
    }
  }
}

double Kernel(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
              const GpHyperparameters& h) {
  if (a.size() != h.length_scales.size() || b.size() != h.length_scales.size()) {
    throw std::invalid_argument("Kernel: input size does not match the number of length scales");
  }
  const double r2 = ((a - b).array() / h.length_scales.array()).square().sum();
  return h.signal_variance * std::exp(-0.5 * r2);
}

Eigen::MatrixXd ScaledColumns(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& length_scales) {
  if (inputs.cols() != length_scales.size()) {
    throw std::invalid_argument("input matrix has " + std::to_string(inputs.cols()) + " columns, expected " +
                                std::to_string(length_scales.size()));
  }
  return (inputs.transpose().array().colwise() / length_scales.array()).matrix();
}

void ScaledKernelMatrixInto(const Eigen::MatrixXd& u, const Eigen::VectorXd& u_sq_norms, const Eigen::MatrixXd& v,
                            const Eigen::VectorXd& v_sq_norms, double signal_variance, Eigen::Ref<Eigen::MatrixXd> out) {
  if (out.rows() != u.cols() || out.cols() != v.cols()) {
    throw std::invalid_argument("ScaledKernelMatrixInto: output block has the wrong size");
  }
  // |u - v|^2 = |u|^2 + |v|^2 - 2 u.v: one GEMM for the whole block, then one
  // pass per column (clamped: rounding can make a tiny distance negative).
  out.noalias() = -2.0 * (u.transpose() * v);
  for (Eigen::Index j = 0; j < out.cols(); ++j) {
    auto c = out.col(j).array();
    c = signal_variance * (-0.5 * ((c + u_sq_norms.array()) + v_sq_norms[j]).max(0.0)).exp();
  }
}

Eigen::MatrixXd ScaledKernelMatrix(const Eigen::MatrixXd& u, const Eigen::VectorXd& u_sq_norms,
                                   const Eigen::MatrixXd& v, const Eigen::VectorXd& v_sq_norms,
                                   double signal_variance) {
  Eigen::MatrixXd k(u.cols(), v.cols());
  ScaledKernelMatrixInto(u, u_sq_norms, v, v_sq_norms, signal_variance, k);
  return k;
}

Eigen::MatrixXd WeightedKernelInputGradient(const Eigen::MatrixXd& centres, const Eigen::VectorXd& inv_length_scales,
                                            const Eigen::MatrixXd& queries, const Eigen::MatrixXd& w) {
  const Eigen::VectorXd a = w.colwise().sum().transpose();  // n
  const Eigen::MatrixXd b = centres * w;                    // D x n
  return -(((queries.array().rowwise() * a.transpose().array()) - b.array()).colwise() * inv_length_scales.array())
              .matrix()
              .transpose();
}

Eigen::MatrixXd KernelMatrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const GpHyperparameters& h) {
  const Eigen::MatrixXd ua = ScaledColumns(a, h.length_scales);
  const Eigen::MatrixXd ub = ScaledColumns(b, h.length_scales);
  return ScaledKernelMatrix(ua, ua.colwise().squaredNorm().transpose(), ub, ub.colwise().squaredNorm().transpose(),
                            h.signal_variance);
}

}  // namespace rockex::gp
