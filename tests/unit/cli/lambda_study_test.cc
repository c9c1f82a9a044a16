// Tests for the Fig. 6 statistics: trials from estimate streams (prior at
// step 0, skipped, repeated and stale steps) and per-step mean / sample sd.
#include "cli/lambda_study.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ukf/rock_state.h"

namespace rockex::cli {
namespace {

rig::RockEstimate Make(uint64_t step, double length_m, double variance, double nis, bool updated = true, bool stale = false) {
  rig::RockEstimate e;
  e.step = step;
  e.mean(ukf::kLambdaR) = length_m;
  e.covariance(ukf::kLambdaR, ukf::kLambdaR) = variance;
  e.nis = nis;
  e.updated = updated;
  e.stale = stale;
  return e;
}

TEST(TrialFromEstimates, StartsAtTheInitialisationAndHoldsSkippedOrStaleSteps) {
  const std::vector<rig::RockEstimate> es{
      Make(0, 0.0, 0.0, 0.0, false, true),  // "not initialised" (stale): dropped
      Make(0, 0.15, 4e-3, 0.0),             // prior
      Make(1, 0.12, 2e-3, 1.5),
      Make(3, 0.11, 1e-3, 2.5),             // step 2 missing: held
      Make(3, 0.105, 9e-4, 0.7),            // step 3 again: replaces
      Make(4, 0.5, 9e-4, 0.0, false, true), // stale: value held, no NIS
  };
  const LambdaTrial t = TrialFromEstimates(es, "train_small", 0.10);
  ASSERT_EQ(t.length_m.size(), 5u);
  EXPECT_EQ(t.rock_id, "train_small");
  EXPECT_DOUBLE_EQ(t.length_m[0], 0.15);
  EXPECT_DOUBLE_EQ(t.length_m[1], 0.12);
  EXPECT_DOUBLE_EQ(t.length_m[2], 0.12);
  EXPECT_DOUBLE_EQ(t.length_m[3], 0.105);
  EXPECT_DOUBLE_EQ(t.length_variance[3], 9e-4);
  EXPECT_DOUBLE_EQ(t.length_m[4], 0.105);
  EXPECT_TRUE(std::isnan(t.nis[0]));
  EXPECT_DOUBLE_EQ(t.nis[1], 1.5);
  EXPECT_TRUE(std::isnan(t.nis[2]));
  EXPECT_DOUBLE_EQ(t.nis[3], 0.7);
  EXPECT_TRUE(std::isnan(t.nis[4]));
  EXPECT_TRUE(TrialFromEstimates({Make(2, 0.1, 1e-3, 1.0)}, "x", 0.1).length_m.empty());
}

TEST(LambdaStatsPerStep, MeanAndSampleSdAcrossTrialsOfUnequalLength) {
  LambdaTrial a{"r", 0.1, {0.15, 0.10, 0.12}, {4e-4, 1e-4, 1e-4}, {NAN, 1, 1}};
  LambdaTrial b{"r", 0.1, {0.15, 0.14}, {4e-4, 9e-4}, {NAN, 1}};
  const auto s = LambdaStatsPerStep({a, b});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].trials, 2);
  EXPECT_NEAR(s[0].mean_m, 0.15, 1e-15);
  EXPECT_NEAR(s[0].sd_m, 0.0, 1e-15);
  EXPECT_NEAR(s[0].mean_filter_sd_m, 0.02, 1e-15);
  EXPECT_NEAR(s[1].mean_m, 0.12, 1e-15);
  EXPECT_NEAR(s[1].sd_m, std::sqrt(2 * 0.02 * 0.02), 1e-15);  // sd of {0.10, 0.14}, n - 1
  EXPECT_NEAR(s[1].mean_filter_sd_m, 0.02, 1e-15);             // (0.01 + 0.03) / 2
  EXPECT_EQ(s[2].trials, 1);
  EXPECT_NEAR(s[2].mean_m, 0.12, 1e-15);
  EXPECT_EQ(s[2].sd_m, 0.0);
  LambdaTrial bad{"r", 0.1, {0.1, 0.2}, {1e-4}, {NAN, 1}};
  EXPECT_THROW(LambdaStatsPerStep({bad}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::cli
