// k-means++ choice of inducing inputs: M distinct data rows, deterministic
// for a seed, spread (every cluster of the data gets one), duplicates only
// when nothing else is left; bad M throws.
#include "gp/inducing_inputs.h"

#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <vector>

#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

// Index of the row of x equal to z's row k, or -1.
int RowOf(const Eigen::MatrixXd& x, const Eigen::MatrixXd& z, Eigen::Index k) {
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    if (x.row(i) == z.row(k)) return static_cast<int>(i);
  }
  return -1;
}

TEST(InducingInputsTest, DistinctRowsOfTheDataAndDeterministic) {
  const auto data = testing::MakeSyntheticData(200);
  const Eigen::MatrixXd z = ChooseInducingInputs(data.inputs, 50, 3);
  ASSERT_EQ(z.rows(), 50);
  ASSERT_EQ(z.cols(), 8);
  std::set<int> rows;
  for (Eigen::Index k = 0; k < 50; ++k) {
    const int i = RowOf(data.inputs, z, k);
    ASSERT_GE(i, 0) << "inducing input " << k << " is not a data row";
    rows.insert(i);
  }
  EXPECT_EQ(rows.size(), 50u);
  EXPECT_EQ(ChooseInducingInputs(data.inputs, 50, 3), z);
  EXPECT_NE(ChooseInducingInputs(data.inputs, 50, 4), z);
  EXPECT_EQ(ChooseInducingInputs(data.inputs, 200, 1).rows(), 200);  // M = N: every row once
}

// Five tight clusters far apart: five inducing inputs land one in each
// (a uniform choice would miss one with probability 1 - 5!/5^5 = 96 %).
TEST(InducingInputsTest, EveryClusterGetsOne) {
  const auto noise = testing::MakeSyntheticData(250, 9);
  Eigen::MatrixXd x = 1e-3 * noise.inputs;
  for (Eigen::Index i = 0; i < x.rows(); ++i) x(i, 0) += 10.0 * static_cast<double>(i % 5);
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Eigen::MatrixXd z = ChooseInducingInputs(x, 5, seed);
    std::set<long> clusters;
    for (Eigen::Index k = 0; k < 5; ++k) clusters.insert(std::lround(z(k, 0) / 10.0));
    EXPECT_EQ(clusters.size(), 5u) << "seed " << seed;
  }
}

TEST(InducingInputsTest, DuplicateRowsArePickedOnlyWhenNothingElseIsLeft) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(10, 2);
  x(9, 0) = 1.0;  // nine copies of the origin and one other row
  const Eigen::MatrixXd z2 = ChooseInducingInputs(x, 2, 5);
  EXPECT_NE(z2.row(0), z2.row(1));
  const Eigen::MatrixXd z4 = ChooseInducingInputs(x, 4, 5);
  EXPECT_EQ(z4.rows(), 4);
}

TEST(InducingInputsTest, BadInputThrows) {
  const auto data = testing::MakeSyntheticData(10);
  EXPECT_THROW(ChooseInducingInputs(data.inputs, 0, 1), std::invalid_argument);
  EXPECT_THROW(ChooseInducingInputs(data.inputs, 11, 1), std::invalid_argument);
  Eigen::MatrixXd x = data.inputs;
  x(2, 2) = std::nan("");
  EXPECT_THROW(ChooseInducingInputs(x, 3, 1), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
