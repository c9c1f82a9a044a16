// Jittered Cholesky (see cholesky.h).
#include "gp/cholesky.h"

#include <cmath>
#include <stdexcept>

namespace rockex::gp {
namespace {

constexpr Eigen::Index kBlock = 64;  // below this, the plain dense kernels

// Lower triangle of m: L on entry, L^-1 on exit. With L = [A 0; B C]:
// L^-1 = [A^-1 0; -C^-1 B A^-1  C^-1].
void InvertLowerInPlace(Eigen::Ref<Eigen::MatrixXd> m) {
  const Eigen::Index n = m.rows();
  if (n <= kBlock) {
    Eigen::MatrixXd inv = Eigen::MatrixXd::Identity(n, n);
    m.triangularView<Eigen::Lower>().solveInPlace(inv);
    m.triangularView<Eigen::Lower>() = inv;
    return;
  }
  const Eigen::Index h = n / 2;
  auto a = m.topLeftCorner(h, h);
  auto b = m.bottomLeftCorner(n - h, h);
  auto c = m.bottomRightCorner(n - h, n - h);
  a.triangularView<Eigen::Lower>().solveInPlace<Eigen::OnTheRight>(b);  // B A^-1
  c.triangularView<Eigen::Lower>().solveInPlace(b);                     // C^-1 B A^-1
  b = -b;
  InvertLowerInPlace(a);
  InvertLowerInPlace(c);
}

// Lower triangle of m: M on entry, M^T M on exit. With M = [A 0; B C]:
// M^T M = [A^T A + B^T B, .; C^T B, C^T C].
void LowerGramInPlace(Eigen::Ref<Eigen::MatrixXd> m) {
  const Eigen::Index n = m.rows();
  if (n <= kBlock) {
    const Eigen::MatrixXd t = m.triangularView<Eigen::Lower>();
    m.triangularView<Eigen::Lower>() = t.transpose() * t;
    return;
  }
  const Eigen::Index h = n / 2;
  auto a = m.topLeftCorner(h, h);
  auto b = m.bottomLeftCorner(n - h, h);
  auto c = m.bottomRightCorner(n - h, n - h);
  LowerGramInPlace(a);
  a.selfadjointView<Eigen::Lower>().rankUpdate(b.transpose());
  // C^T B cannot be formed in place; the block above the diagonal, which no
  // recursive call touches, holds its transpose B^T C instead of a temporary.
  auto scratch = m.topRightCorner(h, n - h);
  scratch.noalias() = b.transpose() * c.triangularView<Eigen::Lower>();
  b = scratch.transpose();
  LowerGramInPlace(c);
}

}  // namespace

void InvertLowerTriangularInPlace(Eigen::Ref<Eigen::MatrixXd> m) {
  if (m.rows() != m.cols()) throw std::invalid_argument("InvertLowerTriangularInPlace: matrix is not square");
  InvertLowerInPlace(m);
}

void InverseFromCholeskyInPlace(Eigen::Ref<Eigen::MatrixXd> m) {
  InvertLowerInPlace(m);
  LowerGramInPlace(m);
}

Eigen::MatrixXd InverseFromCholesky(const Eigen::MatrixXd& l) {
  Eigen::MatrixXd m = l;
  InverseFromCholeskyInPlace(m);
  return m;
}

namespace {

// The shared checks and jitter schedule. try_factor(diagonal) factorises the
// covariance with its diagonal replaced by `diagonal` (nullptr: unchanged)
// and says whether that succeeded. The jittered diagonal is accumulated step
// by step, as adding to a copy of the matrix would.
template <typename TryFactor>
CholeskyStatus FactorWithJitterSchedule(const Eigen::Ref<const Eigen::MatrixXd>& covariance, TryFactor try_factor) {
  CholeskyStatus status;
  if (covariance.rows() != covariance.cols() || covariance.rows() == 0) {
    status.error = "covariance matrix is empty or not square";
    return status;
  }
  if (!covariance.allFinite()) {
    status.error = "covariance matrix has non-finite entries";
    return status;
  }
  if (try_factor(nullptr)) {
    status.ok = true;
    return status;
  }
  const double mean_diag = covariance.diagonal().mean();
  if (!(mean_diag > 0.0)) {
    status.error = "covariance matrix has a non-positive mean diagonal";
    return status;
  }
  Eigen::VectorXd diagonal = covariance.diagonal();
  double added = 0.0;
  for (double rel = 1e-12; rel <= 1.0001e-6; rel *= 10.0) {
    const double jitter = rel * mean_diag;
    diagonal.array() += jitter - added;
    added = jitter;
    if (try_factor(&diagonal)) {
      status.ok = true;
      status.jitter = jitter;
      return status;
    }
  }
  status.error = "covariance matrix is not positive definite even with jitter 1e-6 x mean diagonal";
  return status;
}

}  // namespace

CholeskyStatus FactorWithJitter(const Eigen::MatrixXd& covariance, Eigen::LLT<Eigen::MatrixXd>& llt) {
  Eigen::MatrixXd jittered;
  return FactorWithJitterSchedule(covariance, [&](const Eigen::VectorXd* diagonal) {
    if (diagonal == nullptr) {
      llt.compute(covariance);
    } else {
      jittered = covariance;
      jittered.diagonal() = *diagonal;
      llt.compute(jittered);
    }
    return llt.info() == Eigen::Success;
  });
}

CholeskyStatus FactorWithJitterInPlace(const Eigen::Ref<const Eigen::MatrixXd>& covariance,
                                       Eigen::Ref<Eigen::MatrixXd> factor) {
  if (factor.rows() != covariance.rows() || factor.cols() != covariance.cols()) {
    throw std::invalid_argument("FactorWithJitterInPlace: factor and covariance differ in size");
  }
  return FactorWithJitterSchedule(covariance, [&](const Eigen::VectorXd* diagonal) {
    factor.triangularView<Eigen::Lower>() = covariance;
    if (diagonal != nullptr) factor.diagonal() = *diagonal;
    const Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>> llt(factor);  // factorises `factor` in place
    return llt.info() == Eigen::Success;
  });
}

}  // namespace rockex::gp
