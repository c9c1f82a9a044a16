// The ARD squared-exponential covariance of one output's GP (paper eq. 10)
// and its hyperparameters, in raw data units.
#pragma once

#include <Eigen/Core>

namespace rockex::gp {

// gamma_i = [sigma_n^2, sigma_f^2, W] of eq. 11, plus a constant prior mean m:
// y = m + f(xi) + eps, f ~ GP(0, k), eps ~ N(0, sigma_n^2), with
//   k(xi, xi') = sigma_f^2 exp(-1/2 (xi - xi')^T W^-1 (xi - xi')),
//   W = diag(length_scales^2).
// Everything is in the data's own units: length_scales[d] in the units of
// input d, variances in (output units)^2, prior_mean in output units.
struct GpHyperparameters {
  double signal_variance = 1.0;  // sigma_f^2 > 0
  double noise_variance = 1e-2;  // sigma_n^2 > 0
  Eigen::VectorXd length_scales;  // l_d > 0, one per input dimension
  double prior_mean = 0.0;        // m, finite
};

// Throws std::invalid_argument unless every field is finite, the variances
// and length scales are > 0 and length_scales has `input_dim` entries.
void ValidateHyperparameters(const GpHyperparameters& h, Eigen::Index input_dim);

// k(a, b) of eq. 10 (no noise term). a, b: input vectors of length D.
double Kernel(const Eigen::Ref<const Eigen::VectorXd>& a, const Eigen::Ref<const Eigen::VectorXd>& b,
              const GpHyperparameters& h);

// K[i, j] = k(a_i, b_j) for the rows of a (n x D) and b (m x D): n x m.
Eigen::MatrixXd KernelMatrix(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const GpHyperparameters& h);

// Columns of the returned D x n matrix are the rows of `inputs` divided
// element-wise by the length scales: the coordinates in which eq. 10 is an
// isotropic exp(-|u - u'|^2 / 2).
Eigen::MatrixXd ScaledColumns(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& length_scales);

// sigma_f^2 exp(-|u_i - v_j|^2 / 2) for scaled columns u (D x n), v (D x m),
// with the precomputed squared column norms; n x m.
Eigen::MatrixXd ScaledKernelMatrix(const Eigen::MatrixXd& u, const Eigen::VectorXd& u_sq_norms,
                                   const Eigen::MatrixXd& v, const Eigen::VectorXd& v_sq_norms,
                                   double signal_variance);

// The same block written into `out` (n x m, already sized; distinct from u
// and v) without allocating: the fitting loop's reusable kernel buffer.
// Throws std::invalid_argument when out is not n x m.
void ScaledKernelMatrixInto(const Eigen::MatrixXd& u, const Eigen::VectorXd& u_sq_norms, const Eigen::MatrixXd& v,
                            const Eigen::VectorXd& v_sq_norms, double signal_variance, Eigen::Ref<Eigen::MatrixXd> out);

// The input gradient of sum_j c_j k(x*_q, x_j) over the kernel's centres
// x_j, given the weights w_jq = c_j k(x*_q, x_j) (N x n):
//   d/d xi*_qd = -(1/l_d) sum_j w_jq (u*_qd - u_jd),
// with u = centres (D x N) and u* = queries (D x n) in scaled coordinates
// (ScaledColumns) and inv_length_scales = 1 / l (D). n x D. The exact and
// the sparse GP's mean and variance gradients are this with different c.
Eigen::MatrixXd WeightedKernelInputGradient(const Eigen::MatrixXd& centres, const Eigen::VectorXd& inv_length_scales,
                                            const Eigen::MatrixXd& queries, const Eigen::MatrixXd& w);

}  // namespace rockex::gp
