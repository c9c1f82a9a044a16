// Tests for the chi-square quantiles and the averaged-NIS consistency test:
// table values (Abramowitz & Stegun 26.4 / NIST), the bounds' definition,
// and a Monte Carlo check that a consistent NIS stream passes.
#include "ukf/consistency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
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

// NIS runs: `runs` runs of `per_run` chi2(3) draws, each scaled by `scale`
// (called once per draw with the generator).
template <class Scale>
std::vector<std::vector<double>> NisRuns(std::mt19937_64& rng, int runs, int per_run, Scale scale) {
  std::chi_squared_distribution<double> chi2(3.0);
  std::vector<std::vector<double>> out(static_cast<std::size_t>(runs));
  for (auto& run : out) {
    for (int k = 0; k < per_run; ++k) run.push_back(scale(rng) * chi2(rng));
  }
  return out;
}

// A per-draw scale: `tail` with probability 1 %, else `bulk`.
auto OnePercentTail(double tail, double bulk) {
  return [tail, bulk](std::mt19937_64& g) { return std::uniform_real_distribution<double>(0.0, 1.0)(g) < 0.01 ? tail : bulk; };
}

std::vector<double> Flatten(const std::vector<std::vector<double>>& runs) {
  std::vector<double> all;
  for (const auto& run : runs) all.insert(all.end(), run.begin(), run.end());
  return all;
}

struct Coverage {
  double bootstrap = 0.0;  // fraction of repetitions whose bootstrap interval holds 3
  double chi2 = 0.0;       // ... whose average lies within the chi-square bounds
  double width_ratio = 0.0;  // mean bootstrap width / chi-square width
};

template <class Scale>
Coverage CoverageOf(Scale scale, int repetitions, uint64_t seed) {
  std::mt19937_64 rng(seed);
  Coverage c;
  for (int r = 0; r < repetitions; ++r) {
    const auto runs = NisRuns(rng, 60, 24, scale);
    const NisBootstrap b = BootstrapAverageNis(runs, 3, 0.95, 1000, seed + static_cast<uint64_t>(r));
    const NisConsistency t = AverageNisTest(Flatten(runs), 3, 0.95);
    EXPECT_NEAR(b.average_nis, t.average_nis, 1e-12);
    c.bootstrap += b.contains_dim ? 1.0 : 0.0;
    c.chi2 += t.within ? 1.0 : 0.0;
    c.width_ratio += (b.upper - b.lower) / (t.upper - t.lower);
  }
  c.bootstrap /= repetitions;
  c.chi2 /= repetitions;
  c.width_ratio /= repetitions;
  std::printf("coverage over %d repetitions: bootstrap %.3f, chi-square %.3f; width ratio %.2f\n", repetitions,
              c.bootstrap, c.chi2, c.width_ratio);
  return c;
}

TEST(BootstrapAverageNis, AgreesWithTheChiSquareBoundsOnAConsistentStream) {
  // Independent chi2(3) NIS: both intervals describe the same sampling
  // distribution, so they are about equally wide and both cover 3 about 95 %
  // of the time (200 repetitions: binomial sd 1.5 %).
  const Coverage c = CoverageOf([](std::mt19937_64&) { return 1.0; }, 200, 11);
  EXPECT_NEAR(c.width_ratio, 1.0, 0.1);
  EXPECT_GT(c.bootstrap, 0.89);
  EXPECT_GT(c.chi2, 0.89);
}

TEST(BootstrapAverageNis, WidensForAHeavyTailWithTheRightMean) {
  // 1 % of updates have 50x the predicted innovation variance, the rest
  // 0.505x: E[NIS] = 3 exactly, the filter's covariance is right on
  // average, yet the chi-square test, which assumes chi2(3) draws, rejects
  // it most of the time. The bootstrap interval widens to the data's spread
  // and still covers 3 (a percentile bootstrap of a skewed mean
  // under-covers somewhat: at least 85 %).
  const Coverage c = CoverageOf(OnePercentTail(50.0, 0.505), 200, 12);
  EXPECT_GT(c.width_ratio, 2.5);
  EXPECT_GT(c.bootstrap, 0.85);
  EXPECT_LT(c.chi2, 0.6);
}

TEST(BootstrapAverageNis, RejectsAnOverconfidentFilterDespiteTheTail) {
  // The same tail with the bulk at 1.0x: E[NIS] = 3 * 1.48 = 4.5, a filter
  // too confident by half; the interval excludes 3 in most repetitions.
  const Coverage c = CoverageOf(OnePercentTail(50.0, 1.0), 100, 13);
  EXPECT_LT(c.bootstrap, 0.3);
}

TEST(BootstrapAverageNis, KeepsTheCorrelationWithinRuns) {
  // Each run has its own scale (0.5x or 1.5x, mean 1): the updates of a run
  // are not independent, so 1440 updates carry the information of about 60
  // runs. Resampling runs sees that; the chi-square bounds do not.
  std::mt19937_64 rng(14);
  std::chi_squared_distribution<double> chi2(3.0);
  std::vector<std::vector<double>> runs(60);
  for (auto& run : runs) {
    const double s = std::uniform_real_distribution<double>(0.0, 1.0)(rng) < 0.5 ? 0.5 : 1.5;
    for (int k = 0; k < 24; ++k) run.push_back(s * chi2(rng));
  }
  const NisBootstrap b = BootstrapAverageNis(runs, 3);
  const NisConsistency t = AverageNisTest(Flatten(runs), 3);
  EXPECT_GT(b.upper - b.lower, 2.0 * (t.upper - t.lower));
  EXPECT_EQ(b.runs, 60);
  EXPECT_EQ(b.samples, 1440);
}

TEST(BootstrapAverageNis, IsDeterministicSkipsUnusableValuesAndRejectsBadArguments) {
  std::mt19937_64 rng(15);
  auto runs = NisRuns(rng, 10, 5, [](std::mt19937_64&) { return 1.0; });
  const NisBootstrap a = BootstrapAverageNis(runs, 3, 0.95, 500, 7);
  const NisBootstrap b = BootstrapAverageNis(runs, 3, 0.95, 500, 7);
  EXPECT_EQ(a.lower, b.lower);
  EXPECT_EQ(a.upper, b.upper);
  EXPECT_LE(a.lower, a.average_nis);
  EXPECT_GE(a.upper, a.average_nis);
  runs[0].push_back(std::numeric_limits<double>::quiet_NaN());
  runs[1].push_back(-1.0);
  runs.emplace_back();  // a run without an update
  const NisBootstrap c = BootstrapAverageNis(runs, 3, 0.95, 500, 7);
  EXPECT_EQ(c.runs, 10);
  EXPECT_EQ(c.samples, 50);
  EXPECT_DOUBLE_EQ(c.average_nis, a.average_nis);
  EXPECT_THROW(BootstrapAverageNis(runs, 0), std::invalid_argument);
  EXPECT_THROW(BootstrapAverageNis(runs, 3, 1.0), std::invalid_argument);
  EXPECT_THROW(BootstrapAverageNis(runs, 3, 0.95, 10), std::invalid_argument);
  EXPECT_THROW(BootstrapAverageNis({{1.0, 2.0}}, 3), std::invalid_argument);
  EXPECT_THROW(BootstrapAverageNis({}, 3), std::invalid_argument);
}

// The shape of a chi2(3) stream matches the chi-square figures the header
// states; a heavy tail shows in the top-1 % share and the 0.9999 fraction.
TEST(ShapeOfNis, MatchesChiSquareAndSeesAHeavyTail) {
  std::mt19937_64 rng(3);
  std::chi_squared_distribution<double> chi2(3.0);
  std::vector<double> nis(200000);
  for (double& v : nis) v = chi2(rng);
  const NisShape s = ShapeOfNis(nis, 3);
  EXPECT_EQ(s.samples, 200000);
  EXPECT_NEAR(s.chi2_median, 2.365974, 1e-6);
  EXPECT_NEAR(s.median, s.chi2_median, 0.03);
  EXPECT_NEAR(s.above_95, 0.05, 0.003);
  EXPECT_NEAR(s.above_9999, 1e-4, 1e-4);
  EXPECT_NEAR(s.top_percent_share, 0.045, 0.003);
  for (std::size_t i = 0; i < nis.size(); i += 500) nis[i] = 400.0;  // 0.2 % huge values
  const NisShape tail = ShapeOfNis(nis, 3);
  EXPECT_GT(tail.above_9999, 0.0019);
  EXPECT_GT(tail.top_percent_share, 0.2);
}

TEST(ShapeOfNis, SkipsUnusableValuesAndWorkedExample) {
  const std::vector<double> nis{1.0, 2.0, 3.0, 100.0, std::numeric_limits<double>::quiet_NaN(), -1.0};
  const NisShape s = ShapeOfNis(nis, 3);
  EXPECT_EQ(s.samples, 4);
  EXPECT_DOUBLE_EQ(s.median, 3.0);  // nearest rank of 4 values at 0.5: index 2
  EXPECT_DOUBLE_EQ(s.above_95, 0.25);
  EXPECT_DOUBLE_EQ(s.above_9999, 0.25);  // 100 > 21.1
  EXPECT_DOUBLE_EQ(s.top_percent_share, 100.0 / 106.0);  // one value is the top 1 %
  const NisShape none = ShapeOfNis({}, 3);
  EXPECT_EQ(none.samples, 0);
  EXPECT_EQ(none.median, 0.0);
  EXPECT_THROW(ShapeOfNis(nis, 0), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::ukf
