// Table II cells from a campaign's trials.csv: rates without aborted trials,
// failure reasons by their first part, per-rock rates, clear errors on a
// malformed file.
#include "campaign/table.h"

#include <gtest/gtest.h>

namespace rockex::campaign {
namespace {

const char* kCsv =
    "trial,condition,controller,rock_id,rock_length_m,seed,rock_x_m,final_stage,steps,r_r_m,length_estimate_m,"
    "rock_in_bucket,rock_clearance_m,success,aborted,reason,counters,wall_s,rig\n"
    "0,other-rocks-flat,gp,other_small,0.08,1,0.6,STAGE_DONE,12,0.1,0.09,1,0.02,1,,\"captured\",syncs=1 ,9,r-1\n"
    "1,other-rocks-flat,gp,other_large,0.22,2,0.6,STAGE_DONE,30,0.2,0.2,0,,0,,\"rock not in the bucket; a, b\","
    "syncs=1 ,9,r-2\n"
    "2,other-rocks-flat,gp,other_small,0.08,3,0.6,STAGE_FAILED,80,0.3,0.1,0,,0,,\"controller did not finish the "
    "scoop\",syncs=1 ,9,r-1\n"
    "3,other-rocks-flat,gp,other_large,0.22,4,0.6,none,0,,,0,,0,estimator,\"aborted: estimator died\",,9,r-2\n"
    "4,other-rocks-flat,gp,other_large,0.22,5,0.6,STAGE_DONE,20,0.1,0.2,0,,0,,\"rock not in the bucket\",,9,r-1\n";

TEST(Table, SummarisesACampaignWithoutItsAbortedTrials) {
  const auto trials = ParseTrialsCsv(kCsv, "t.csv");
  ASSERT_EQ(trials.size(), 5u);
  EXPECT_EQ(trials[1].reason, "rock not in the bucket; a, b");
  const CellSummary c = Summarize(trials);
  EXPECT_EQ(c.trials, 4);
  EXPECT_EQ(c.successes, 1);
  EXPECT_EQ(c.aborted, 1);
  EXPECT_DOUBLE_EQ(c.rate(), 0.25);
  const auto w = Wilson95(1, 4);
  EXPECT_DOUBLE_EQ(c.wilson.low, w.low);
  EXPECT_DOUBLE_EQ(c.wilson.high, w.high);
  EXPECT_EQ(c.failures.at("rock not in the bucket"), 1);
  EXPECT_EQ(c.failures.at("rock not in the bucket (a, b)"), 1);
  EXPECT_EQ(c.failures.at("controller did not finish the scoop"), 1);
  EXPECT_EQ(c.failures.size(), 3u);
  EXPECT_EQ(c.per_rock.at("other_small").trials, 2);
  EXPECT_EQ(c.per_rock.at("other_small").successes, 1);
  EXPECT_EQ(c.per_rock.at("other_large").trials, 2);  // the aborted one is not judged
  EXPECT_EQ(c.per_rock.at("other_large").successes, 0);
  EXPECT_EQ(FormatCell(c), "0.25 (1/4) [0.05, 0.70]");
}

TEST(Table, FailureCategoriesDropTheNumbers) {
  EXPECT_EQ(FailureCategory("controller did not finish the scoop; rock too far: r_R 0.3074 m > 0.3000 m"),
            "controller did not finish the scoop (rock too far)");
  EXPECT_EQ(FailureCategory("controller did not finish the scoop; step limit reached"),
            "controller did not finish the scoop (step limit reached)");
  EXPECT_EQ(FailureCategory("rock not in the bucket"), "rock not in the bucket");
}

TEST(Table, AnEmptyCellHasNoRate) {
  const CellSummary c = Summarize({});
  EXPECT_EQ(c.trials, 0);
  EXPECT_EQ(FormatCell(c), "-");
}

TEST(Table, MalformedFilesAreRejectedWithTheLine) {
  EXPECT_THROW(ParseTrialsCsv("", "t.csv"), std::invalid_argument);
  try {
    ParseTrialsCsv("trial,rock_id,success,reason\n", "t.csv");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:1: no column 'aborted'"), std::string::npos) << e.what();
  }
  try {
    ParseTrialsCsv("trial,rock_id,success,aborted,reason\n0,a,1,,x\n1,b,yes,,x\n", "t.csv");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("t.csv:3: success 'yes'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseTrialsCsv("trial,rock_id,success,aborted,reason\n0,a,1\n", "t.csv"), std::invalid_argument);
  EXPECT_THROW(ParseTrialsCsv("trial,rock_id,success,aborted,reason\nx,a,1,,r\n", "t.csv"), std::invalid_argument);
}

TEST(Table, DifferingTrialsCompareTheSameScenarioOnly) {
  const auto a = ParseTrialsCsv(kCsv, "a.csv");
  EXPECT_EQ(a[0].steps, 12);
  EXPECT_EQ(a[3].steps, 0);
  // b: trial 0 fails, 1 succeeds, 2 fails as in a, 3 is judged but aborted in a, 4 absent, 9 only in b.
  const char* kB =
      "trial,rock_id,success,aborted,reason,steps\n"
      "1,other_large,1,,captured,14\n"
      "0,other_small,0,,rock not in the bucket; scoop complete,17\n"
      "2,other_small,0,,controller did not finish the scoop,80\n"
      "3,other_large,1,,captured,13\n"
      "9,other_small,1,,captured,12\n";
  const auto b = ParseTrialsCsv(kB, "b.csv");
  const auto d = DifferingTrials(a, b);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].a.trial, 0);
  EXPECT_TRUE(d[0].a.success);
  EXPECT_FALSE(d[0].b.success);
  EXPECT_EQ(d[1].a.trial, 1);
  EXPECT_EQ(FormatVerdict(d[0].a), "S (12 steps)");
  EXPECT_EQ(FormatVerdict(d[0].b), "rock not in the bucket; scoop complete (17 steps)");
  EXPECT_TRUE(DifferingTrials(a, a).empty());
  TrialOutcome no_steps;
  no_steps.reason = "rock too far";
  EXPECT_EQ(FormatVerdict(no_steps), "rock too far");
  EXPECT_THROW(ParseTrialsCsv("trial,rock_id,success,aborted,reason,steps\n0,a,1,,x,many\n", "t.csv"),
               std::invalid_argument);
}

TEST(Table, ThePapersRates) {
  EXPECT_DOUBLE_EQ(PaperRate(Condition::kTrainRocksFlat), 1.00);
  EXPECT_DOUBLE_EQ(PaperRate(Condition::kOtherRocksFlat), 0.90);
  EXPECT_DOUBLE_EQ(PaperRate(Condition::kTrainRocksDisturbed), 0.85);
}

}  // namespace
}  // namespace rockex::campaign
