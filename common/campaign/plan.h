// Capture campaigns (the paper's Table II): the seeded scenarios of each test
// condition, how a trial is judged from ground truth, and the success-rate
// summary with its Wilson 95% interval. No DDS, no I/O.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rockex::campaign {

// The three rows of Table II.
enum class Condition { kTrainRocksFlat, kOtherRocksFlat, kTrainRocksDisturbed };
// "train-rocks-flat" | "other-rocks-flat" | "train-rocks-disturbed"; throws std::invalid_argument.
Condition ParseCondition(const std::string& name);
std::string ToString(Condition c);

struct TrialScenario {
  int trial = 0;             // 0-based
  std::string soil;          // "flat" | "disturbed"
  std::string rock_id;       // a named rock of the simulator, or "random"
  uint64_t seed = 0;         // scenario seed (soil, random rock, noise)
  double rock_x_m = 0;       // rock placement (world x)
};

// Trial k of a campaign: rocks cycle through the condition's rock set, the
// seed is derived from (campaign seed, k), and the rock placement jitters by
// up to +-jitter_m around nominal_rock_x_m. Same arguments, same scenarios.
TrialScenario MakeTrial(Condition c, int trial, uint64_t campaign_seed, double nominal_rock_x_m = 0.60,
                        double jitter_m = 0.02);
const std::vector<std::string>& RockSet(Condition c);

// A trial succeeds when, after the scoop, the rock is inside the bucket and
// lifted clear of the soil (its lowest point above the soil under it).
struct Verdict {
  bool success = false;
  std::string reason;
};
Verdict Judge(bool controller_done, bool rock_in_bucket, double rock_clearance_m, double min_clearance_m = 0.005);

// Wilson score interval for `successes` out of `trials` at z = 1.96 (95%).
struct Interval {
  double low = 0, high = 0;
};
Interval Wilson95(int successes, int trials);

}  // namespace rockex::campaign
