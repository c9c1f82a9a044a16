// Tests for the chi-square quantiles and the averaged-NIS consistency test:
// table values (Abramowitz & Stegun 26.4 / NIST), the bounds' definition,
// and a Monte Carlo check that a consistent NIS stream passes.
#include "ukf/consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

namespace rockex::ukf {
namespace {

TEST(RegularizedGammaP, MatchesClosedFormsForSmallShapes) {
  // P(1, x) = 1 - e^-x; P(1/2, x) = erf(sqrt(x)).
  for (double x : {0.01, 0.5, 1.0, 3.0, 10.0, 40.0}) {
    EXPECT_NEAR(RegularizedGammaP(1.0, x), 1.0 - std::exp(-x), 1e-13) << x;
    EXPECT_NEAR(RegularizedGammaP(0.5, x), std::erf(std::sqrt(x)), 1e-13) << x;
  }
  EXPECT_EQ(RegularizedGammaP(2.0, 0.0), 0.0);
}

TEST(ChiSquareQuantile, MatchesTableValues) {
  EXPECT_NEAR(ChiSquareQuantile(0.025, 3), 0.215795, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 3), 9.348404, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 3), 7.814728, 1e-6);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 100), 74.22193, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 100), 129.5612, 1e-4);
  // Round trip at a large dof (3 x 600 samples, as in the lambda study).
  const double q = ChiSquareQuantile(0.975, 1800);
  EXPECT_NEAR(RegularizedGammaP(900.0, 0.5 * q), 0.975, 1e-10);
}

TEST(ChiSquareQuantile, RejectsBadArguments) {
  EXPECT_THROW(ChiSquareQuantile(0.0, 3), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(1.0, 3), std::invalid_argument);
  EXPECT_THROW(ChiSquareQuantile(0.5, 0), std::invalid_argument);
  EXPECT_THROW(RegularizedGammaP(-1.0, 1.0), std::invalid_argument);
}

TEST(AverageNisTest, BoundsAreTheScaledChiSquareQuantiles) {
  const std::vector<double> nis{1.0, 2.0, 3.0, 6.0, std::numeric_limits<double>::quiet_NaN(), -1.0};
  const NisConsistency r = AverageNisTest(nis, 3);
  EXPECT_EQ(r.samples, 4);  // NaN and the negative entry skipped
  EXPECT_DOUBLE_EQ(r.average_nis, 3.0);
  EXPECT_NEAR(r.lower, ChiSquareQuantile(0.025, 12) / 4.0, 1e-12);
  EXPECT_NEAR(r.upper, ChiSquareQuantile(0.975, 12) / 4.0, 1e-12);
  EXPECT_NEAR(r.lower, 4.403789 / 4.0, 1e-6);   // chi2inv(0.025, 12)
  EXPECT_NEAR(r.upper, 23.33666 / 4.0, 1e-5);   // chi2inv(0.975, 12)
  EXPECT_TRUE(r.within);
}

TEST(AverageNisTest, PassesAConsistentStreamAndFailsAnOverconfidentOne) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  std::vector<double> good, bad;
  for (int k = 0; k < 500; ++k) {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += std::pow(n01(rng), 2);
    good.push_back(s);
    bad.push_back(1.5 * s);  // innovations 22 % larger than the filter thinks
  }
  const NisConsistency g = AverageNisTest(good, 3);
  EXPECT_TRUE(g.within) << g.average_nis << " not in [" << g.lower << ", " << g.upper << "]";
  EXPECT_NEAR(g.lower, 2.789, 0.005);  // Wilson-Hilferty: 2.7891
  EXPECT_NEAR(g.upper, 3.218, 0.005);  // Wilson-Hilferty: 3.2185
  EXPECT_FALSE(AverageNisTest(bad, 3).within);
  EXPECT_THROW(AverageNisTest(std::vector<double>{}, 3), std::invalid_argument);
  EXPECT_THROW(AverageNisTest(good, 0), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::ukf
