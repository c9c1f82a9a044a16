// PackedLowerInverse: |L^-1 b|^2 and L^-1 b against Eigen's triangular
// solve, for sizes that are and are not multiples of the strip height and
// for column counts on both sides of the register group.
#include "gp/triangular.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <stdexcept>

namespace rockex::gp {
namespace {

// The Cholesky factor of a random well-conditioned SPD matrix.
Eigen::MatrixXd RandomFactor(Eigen::Index n, std::mt19937& rng) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd a(n, n);
  for (Eigen::Index i = 0; i < a.size(); ++i) a.data()[i] = g(rng);
  Eigen::MatrixXd k = a * a.transpose() / static_cast<double>(n);
  k.diagonal().array() += 0.5;
  return Eigen::LLT<Eigen::MatrixXd>(k).matrixL();
}

TEST(PackedLowerInverseTest, MatchesTheTriangularSolve) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (const Eigen::Index n : {1, 3, 4, 5, 17, 64, 203}) {
    const Eigen::MatrixXd l = RandomFactor(n, rng);
    const PackedLowerInverse inv(l);
    ASSERT_EQ(inv.size(), n);
    for (const Eigen::Index m : {1, 2, 11, 12, 13, 30}) {
      Eigen::MatrixXd b(n, m);
      for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = g(rng);
      Eigen::MatrixXd expected = b;
      l.triangularView<Eigen::Lower>().solveInPlace(expected);
      const Eigen::MatrixXd got = inv.Apply(b);
      EXPECT_LE((got - expected).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + expected.cwiseAbs().maxCoeff()))
          << "n " << n << " m " << m;
      Eigen::VectorXd sq;
      inv.ColumnSquaredNorms(b, sq);
      ASSERT_EQ(sq.size(), m);
      const Eigen::VectorXd expected_sq = expected.colwise().squaredNorm().transpose();
      EXPECT_LE((sq - expected_sq).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + expected_sq.maxCoeff()))
          << "n " << n << " m " << m;
    }
  }
}

TEST(PackedLowerInverseTest, OnlyTheLowerTriangleIsRead) {
  std::mt19937 rng(3);
  Eigen::MatrixXd l = RandomFactor(9, rng);
  const PackedLowerInverse clean(l);
  l.triangularView<Eigen::StrictlyUpper>().setConstant(1e6);
  const PackedLowerInverse dirty(l);
  const Eigen::MatrixXd b = Eigen::MatrixXd::Ones(9, 2);
  EXPECT_EQ(clean.Apply(b), dirty.Apply(b));
}

TEST(PackedLowerInverseTest, BadSizesAreErrors) {
  EXPECT_THROW(PackedLowerInverse(Eigen::MatrixXd::Identity(3, 4)), std::invalid_argument);
  Eigen::MatrixXd nan = Eigen::MatrixXd::Identity(3, 3);
  nan(2, 0) = std::nan("");
  EXPECT_THROW(PackedLowerInverse{nan}, std::invalid_argument);
  const PackedLowerInverse inv(Eigen::MatrixXd::Identity(3, 3));
  Eigen::VectorXd sq;
  EXPECT_THROW(inv.ColumnSquaredNorms(Eigen::MatrixXd::Ones(4, 1), sq), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
