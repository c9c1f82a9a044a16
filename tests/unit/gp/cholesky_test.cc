// Jittered Cholesky: success, escalation on a singular matrix, failure as a status.
#include "gp/cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <stdexcept>

namespace rockex::gp {
namespace {

TEST(CholeskyTest, PositiveDefiniteNeedsNoJitter) {
  Eigen::Matrix2d k;
  k << 4.0, 2.0, 2.0, 3.0;
  Eigen::LLT<Eigen::MatrixXd> llt;
  const CholeskyStatus s = FactorWithJitter(k, llt);
  ASSERT_TRUE(s.ok);
  EXPECT_EQ(s.jitter, 0.0);
  EXPECT_NEAR(Eigen::MatrixXd(llt.matrixL())(0, 0), 2.0, 1e-15);
}

TEST(CholeskyTest, SingularMatrixGetsJitter) {
  // Rank 1: ones(3, 3); Eigen's LLT refuses the zero pivots.
  const Eigen::MatrixXd k = Eigen::MatrixXd::Ones(3, 3);
  Eigen::LLT<Eigen::MatrixXd> llt;
  const CholeskyStatus s = FactorWithJitter(k, llt);
  ASSERT_TRUE(s.ok) << s.error;
  EXPECT_GT(s.jitter, 0.0);
  EXPECT_LE(s.jitter, 1e-6);
}

TEST(CholeskyTest, IndefiniteMatrixIsAStatusNotACrash) {
  Eigen::Matrix2d k;
  k << 1.0, 0.0, 0.0, -1.0;
  Eigen::LLT<Eigen::MatrixXd> llt;
  const CholeskyStatus s = FactorWithJitter(k, llt);
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.error.empty());
  Eigen::Matrix2d bad = Eigen::Matrix2d::Identity();
  bad(1, 0) = std::nan("");
  EXPECT_FALSE(FactorWithJitter(bad, llt).ok);
}

}  // namespace
}  // namespace rockex::gp

namespace rockex::gp {
namespace {

// Sizes below, at and well above the recursion's block size (64), odd splits included.
TEST(CholeskyTest, InverseFromCholeskyEqualsTheDenseInverse) {
  for (int n : {1, 5, 64, 65, 150, 301}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const Eigen::MatrixXd k = a * a.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd l = Eigen::LLT<Eigen::MatrixXd>(k).matrixL();
    const Eigen::MatrixXd inv = InverseFromCholesky(l);
    const Eigen::MatrixXd expected = k.inverse();
    Eigen::MatrixXd diff = (inv - expected).triangularView<Eigen::Lower>();
    EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff()) << "n = " << n;
  }
}

// The allocation-free variants give the allocating ones' results: the in-place
// factor equals LLT's lower triangle (with and without jitter), the in-place
// inverse equals InverseFromCholesky's lower triangle.
TEST(CholeskyTest, InPlaceVariantsEqualTheAllocatingOnes) {
  for (int n : {3, 64, 130, 257}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    Eigen::MatrixXd k = a * a.transpose() + n * Eigen::MatrixXd::Identity(n, n);
    for (bool singular : {false, true}) {
      if (singular) k = Eigen::MatrixXd::Ones(n, n);  // rank 1: needs jitter
      Eigen::LLT<Eigen::MatrixXd> llt;
      const CholeskyStatus s = FactorWithJitter(k, llt);
      Eigen::MatrixXd factor = Eigen::MatrixXd::Constant(n, n, 7.0);
      const CholeskyStatus t = FactorWithJitterInPlace(k, factor);
      ASSERT_TRUE(s.ok && t.ok) << "n = " << n;
      EXPECT_EQ(s.jitter, t.jitter) << "n = " << n;
      EXPECT_EQ(singular, t.jitter > 0.0);
      const Eigen::MatrixXd l = llt.matrixL();
      const Eigen::MatrixXd l_in_place = factor.triangularView<Eigen::Lower>();
      EXPECT_LT((l - l_in_place).cwiseAbs().maxCoeff(), 1e-14 * l.cwiseAbs().maxCoeff()) << "n = " << n;
      if (singular) continue;
      const Eigen::MatrixXd inv = InverseFromCholesky(l);
      InverseFromCholeskyInPlace(factor);
      const Eigen::MatrixXd diff = (inv - factor).triangularView<Eigen::Lower>();
      EXPECT_LT(diff.cwiseAbs().maxCoeff(), 1e-14 * inv.cwiseAbs().maxCoeff()) << "n = " << n;
    }
  }
  Eigen::MatrixXd wrong(2, 3);
  EXPECT_THROW(FactorWithJitterInPlace(Eigen::MatrixXd::Identity(2, 2), wrong), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
