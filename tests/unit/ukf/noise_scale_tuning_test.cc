// The consistent process-noise scale: found on analytic ANIS(s) curves
// (power laws and a non-power law), its stopping rule, the bracket's limits
// and bad parameters.
#include "ukf/noise_scale_tuning.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace rockex::ukf {
namespace {

// A power law ANIS = c s^-p crosses 3 at s* = (c / 3)^(1/p).
TEST(TuneNoiseScale, FindsThePowerLawRootWithinTheTolerance) {
  for (const auto& [c, p] : std::vector<std::pair<double, double>>{{12.0, 1.0}, {0.9, 0.7}, {3.0, 2.0}, {200.0, 1.3}}) {
    const NoiseScaleResult r = TuneNoiseScale([&](double s) { return c * std::pow(s, -p); });
    const double root = std::pow(c / 3.0, 1.0 / p);
    EXPECT_TRUE(r.bracketed && r.converged) << c << " " << p;
    EXPECT_NEAR(r.average_nis / 3.0, 1.0, 0.002) << c << " " << p;
    EXPECT_NEAR(r.scale / root, 1.0, 1.01 * 0.002 / p) << c << " " << p;
    EXPECT_LT(r.evaluations, 12) << "a power law is linear in log-log: regula falsi ends fast";
  }
}

// Already consistent at the start: one evaluation, the start scale.
TEST(TuneNoiseScale, StopsAtAStartInsideTheTolerance) {
  int calls = 0;
  NoiseScaleSearch s;
  s.start_scale = 2.0;
  const NoiseScaleResult r = TuneNoiseScale([&](double) { return ++calls, 3.001; }, s);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(r.evaluations, 1);
  EXPECT_TRUE(r.converged);
  EXPECT_DOUBLE_EQ(r.scale, 2.0);
}

// A curve that is not a power law (an offset and a knee): the Illinois step
// still converges, and the result is the best evaluation.
TEST(TuneNoiseScale, ConvergesOnACurveThatIsNotAPowerLaw) {
  std::vector<double> seen;
  auto anis = [&](double s) {
    const double a = 1.5 + 10.0 / (1.0 + s * s * s);
    seen.push_back(std::abs(std::log(a / 3.0)));
    return a;
  };
  const NoiseScaleResult r = TuneNoiseScale(anis);
  ASSERT_TRUE(r.converged);
  EXPECT_NEAR(r.average_nis, 3.0, 3.0 * 0.002);
  const double root = std::cbrt(10.0 / 1.5 - 1.0);
  EXPECT_NEAR(r.scale, root, 0.01 * root);
  ASSERT_EQ(static_cast<int>(seen.size()), r.evaluations);
  for (double v : seen) EXPECT_LE(seen[static_cast<std::size_t>(r.best_evaluation)], v);
}

// Above the target everywhere: the bracket walks to max_scale and says so.
TEST(TuneNoiseScale, ReportsARangeWithoutARoot) {
  std::vector<double> scales;
  const NoiseScaleResult r = TuneNoiseScale([&](double s) { return scales.push_back(s), 50.0 / (1.0 + 1e-3 * s); });
  EXPECT_FALSE(r.bracketed);
  EXPECT_TRUE(r.above);
  EXPECT_FALSE(r.converged);
  ASSERT_FALSE(scales.empty());
  EXPECT_NEAR(scales.back(), 64.0, 1e-9);
  EXPECT_NEAR(scales[1], 4.0, 1e-12) << "steps of the bracket factor";
  EXPECT_NEAR(r.scale, 64.0, 1e-9) << "the closest evaluation";
  const NoiseScaleResult below = TuneNoiseScale([](double) { return 0.5; });
  EXPECT_FALSE(below.bracketed);
  EXPECT_FALSE(below.above);
}

TEST(TuneNoiseScale, RejectsBadParametersAndAverages) {
  auto ok = [](double s) { return 3.0 / s; };
  NoiseScaleSearch s;
  s.start_scale = 100.0;  // outside [1/64, 64]
  EXPECT_THROW(TuneNoiseScale(ok, s), std::invalid_argument);
  s = {};
  s.bracket_factor = 1.0;
  EXPECT_THROW(TuneNoiseScale(ok, s), std::invalid_argument);
  s = {};
  s.relative_tolerance = 0.0;
  EXPECT_THROW(TuneNoiseScale(ok, s), std::invalid_argument);
  EXPECT_THROW(TuneNoiseScale([](double) { return 0.0; }), std::domain_error);
  EXPECT_THROW(TuneNoiseScale([](double) { return std::nan(""); }), std::domain_error);
}

}  // namespace
}  // namespace rockex::ukf
