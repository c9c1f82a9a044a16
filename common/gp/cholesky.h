// Cholesky factorisation of a GP covariance K + sigma_n^2 I with jitter
// escalation: numerical failure is a returned status, never an abort.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>

namespace rockex::gp {

struct CholeskyStatus {
  bool ok = false;
  double jitter = 0.0;  // what was added to the diagonal (output units^2); 0 when none was needed
  std::string error;    // when !ok
};

// Factorises `covariance` (symmetric, n x n, only its lower triangle is read)
// into `llt`. When it is not numerically positive definite, retries with
// jitter = 1e-12, 1e-11, ... up to 1e-6 times the mean diagonal added to the
// diagonal; fails (ok = false) after that or on a non-finite matrix.
CholeskyStatus FactorWithJitter(const Eigen::MatrixXd& covariance, Eigen::LLT<Eigen::MatrixXd>& llt);

// The same factorisation and jitter schedule without allocating an n x n
// matrix: the lower triangle of `factor` (n x n, sized by the caller, not
// aliasing `covariance`) receives L with L L^T = covariance + jitter I. Its
// strict upper triangle is unspecified on exit, and so is the lower one
// when !ok.
CholeskyStatus FactorWithJitterInPlace(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                                       Eigen::Ref<Eigen::MatrixXd> factor);

// The lower triangle of K^-1 from the Cholesky factor L of K (K = L L^T):
// L^-1 by recursive blocked inversion, then L^-T L^-1, each n^3/3 flops
// (LAPACK potri's count; a solve against the identity costs 2 n^3). Entries
// above the diagonal of the result are unspecified. l: n x n, lower
// triangle used, non-singular.
Eigen::MatrixXd InverseFromCholesky(const Eigen::MatrixXd& l);

// L^-1 in place: the lower triangle of `m` holds L on entry and L^-1 on exit
// (recursive blocked inversion, n^3/3 flops); the strict upper triangle is
// not touched.
void InvertLowerTriangularInPlace(Eigen::Ref<Eigen::MatrixXd> m);

// The same in place: the lower triangle of `m` holds L on entry and that of
// K^-1 on exit; its strict upper triangle is used as scratch (overwritten),
// so no n x n temporary is allocated.
void InverseFromCholeskyInPlace(Eigen::Ref<Eigen::MatrixXd> m);

}  // namespace rockex::gp
