// Campaign planning: seeded scenarios per Table II condition, the verdict
// rule, and the Wilson interval against worked values.
#include <gtest/gtest.h>

#include <set>

#include "campaign/plan.h"

namespace rockex::campaign {
namespace {

TEST(CampaignPlan, ConditionsChooseSoilAndRocks) {
  EXPECT_EQ(MakeTrial(Condition::kTrainRocksFlat, 0, 1).soil, "flat");
  EXPECT_EQ(MakeTrial(Condition::kTrainRocksDisturbed, 0, 1).soil, "disturbed");
  std::set<std::string> train, other;
  for (int k = 0; k < 10; ++k) {
    train.insert(MakeTrial(Condition::kTrainRocksFlat, k, 1).rock_id);
    other.insert(MakeTrial(Condition::kOtherRocksFlat, k, 1).rock_id);
  }
  EXPECT_EQ(train, (std::set<std::string>{"train_small", "train_large"}));
  EXPECT_EQ(other.count("train_small") + other.count("train_large"), 0u);
  EXPECT_EQ(other.size(), 5u);
  EXPECT_THROW(ParseCondition("muddy"), std::invalid_argument);
  EXPECT_EQ(ToString(ParseCondition("other-rocks-flat")), "other-rocks-flat");
}

TEST(CampaignPlan, SameSeedSameScenariosAndJitterWithinBounds) {
  std::set<uint64_t> seeds;
  for (int k = 0; k < 50; ++k) {
    const auto a = MakeTrial(Condition::kTrainRocksFlat, k, 7);
    const auto b = MakeTrial(Condition::kTrainRocksFlat, k, 7);
    EXPECT_EQ(a.seed, b.seed);
    EXPECT_EQ(a.rock_x_m, b.rock_x_m);
    EXPECT_NE(a.seed, MakeTrial(Condition::kTrainRocksFlat, k, 8).seed);
    EXPECT_LE(std::abs(a.rock_x_m - 0.60), 0.02);
    seeds.insert(a.seed);
  }
  EXPECT_EQ(seeds.size(), 50u);
}

TEST(CampaignPlan, VerdictNeedsDoneInBucketAndLifted) {
  EXPECT_TRUE(Judge(true, true, 0.05).success);
  EXPECT_FALSE(Judge(false, true, 0.05).success);
  EXPECT_FALSE(Judge(true, false, 0.05).success);
  EXPECT_FALSE(Judge(true, true, 0.001).success);
}

TEST(CampaignPlan, WilsonIntervalMatchesWorkedValues) {
  // 17/20: Wilson 95% = [0.6396, 0.9476]; 20/20: [0.8389, 1]; 0/20: [0, 0.1611].
  auto a = Wilson95(17, 20);
  EXPECT_NEAR(a.low, 0.6396, 1e-4);
  EXPECT_NEAR(a.high, 0.9476, 1e-4);
  auto b = Wilson95(20, 20);
  EXPECT_NEAR(b.low, 0.8389, 1e-4);
  EXPECT_DOUBLE_EQ(b.high, 1.0);
  auto c = Wilson95(0, 20);
  EXPECT_DOUBLE_EQ(c.low, 0.0);
  EXPECT_NEAR(c.high, 0.1611, 1e-4);
  EXPECT_THROW(Wilson95(3, 2), std::invalid_argument);
  // The interval holds the observed rate, with exact ends at 0/n and n/n
  // (0/3 gave a lower end of 5.6e-17 before, above the rate itself).
  for (int n = 1; n <= 60; ++n) {
    EXPECT_EQ(Wilson95(0, n).low, 0.0) << n;
    EXPECT_EQ(Wilson95(n, n).high, 1.0) << n;
    for (int k = 0; k <= n; ++k) {
      const auto w = Wilson95(k, n);
      EXPECT_LE(w.low, static_cast<double>(k) / n) << k << "/" << n;
      EXPECT_GE(w.high, static_cast<double>(k) / n) << k << "/" << n;
    }
  }
}

}  // namespace
}  // namespace rockex::campaign
