// ARD SE kernel (eq. 10): worked values, matrix form, validation.
#include "gp/kernel.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace rockex::gp {
namespace {

GpHyperparameters TwoD() {
  GpHyperparameters h;
  h.signal_variance = 2.0;
  h.noise_variance = 0.1;
  h.length_scales = Eigen::Vector2d(0.5, 2.0);
  return h;
}

TEST(KernelTest, WorkedValue) {
  // r^2 = (1/0.5)^2 + (2/2)^2 = 5 -> 2 exp(-2.5)
  EXPECT_NEAR(Kernel(Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(0.0, 1.0), TwoD()), 2.0 * std::exp(-2.5), 1e-15);
  EXPECT_DOUBLE_EQ(Kernel(Eigen::Vector2d(1.0, 3.0), Eigen::Vector2d(1.0, 3.0), TwoD()), 2.0);
}

TEST(KernelTest, MatrixMatchesPairwiseKernel) {
  Eigen::MatrixXd a(3, 2), b(2, 2);
  a << 0.1, 0.2, -1.0, 3.0, 0.5, 0.5;
  b << 0.0, 0.0, 0.4, -2.0;
  const Eigen::MatrixXd k = KernelMatrix(a, b, TwoD());
  ASSERT_EQ(k.rows(), 3);
  ASSERT_EQ(k.cols(), 2);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(k(i, j), Kernel(a.row(i).transpose(), b.row(j).transpose(), TwoD()), 1e-14);
  }
}

TEST(KernelTest, RejectsInvalidHyperparameters) {
  GpHyperparameters h = TwoD();
  EXPECT_NO_THROW(ValidateHyperparameters(h, 2));
  EXPECT_THROW(ValidateHyperparameters(h, 3), std::invalid_argument);
  h.length_scales[1] = 0.0;
  EXPECT_THROW(ValidateHyperparameters(h, 2), std::invalid_argument);
  h = TwoD();
  h.noise_variance = std::nan("");
  EXPECT_THROW(ValidateHyperparameters(h, 2), std::invalid_argument);
  h = TwoD();
  h.signal_variance = -1.0;
  EXPECT_THROW(ValidateHyperparameters(h, 2), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
