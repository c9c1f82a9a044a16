#include "campaign/plan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::campaign {

Condition ParseCondition(const std::string& name) {
  if (name == "train-rocks-flat") return Condition::kTrainRocksFlat;
  if (name == "other-rocks-flat") return Condition::kOtherRocksFlat;
  if (name == "train-rocks-disturbed") return Condition::kTrainRocksDisturbed;
  throw std::invalid_argument("unknown condition '" + name +
                              "' (train-rocks-flat, other-rocks-flat, train-rocks-disturbed)");
}

std::string ToString(Condition c) {
  switch (c) {
    case Condition::kTrainRocksFlat: return "train-rocks-flat";
    case Condition::kOtherRocksFlat: return "other-rocks-flat";
    case Condition::kTrainRocksDisturbed: return "train-rocks-disturbed";
  }
  return "?";
}

const std::vector<std::string>& RockSet(Condition c) {
  static const std::vector<std::string> train = {"train_small", "train_large"};
  static const std::vector<std::string> other = {"other_small", "other_flat", "other_round", "other_large", "random"};
  return c == Condition::kOtherRocksFlat ? other : train;
}

namespace {
// SplitMix64: a fixed, documented mixing function, so scenario seeds do not
// depend on the standard library's generators.
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

TrialScenario MakeTrial(Condition c, int trial, uint64_t campaign_seed, double nominal_rock_x_m, double jitter_m) {
  if (trial < 0) throw std::invalid_argument("trial must be >= 0");
  TrialScenario s;
  s.trial = trial;
  s.soil = c == Condition::kTrainRocksDisturbed ? "disturbed" : "flat";
  const auto& rocks = RockSet(c);
  s.rock_id = rocks[static_cast<std::size_t>(trial) % rocks.size()];
  s.seed = Mix(campaign_seed * 1000003ULL + static_cast<uint64_t>(trial));
  const double u = static_cast<double>(Mix(s.seed) >> 11) / 9007199254740992.0;  // [0, 1)
  s.rock_x_m = nominal_rock_x_m + (2 * u - 1) * jitter_m;
  return s;
}

Verdict Judge(bool controller_done, bool rock_in_bucket, double rock_clearance_m, double min_clearance_m) {
  if (!controller_done) return {false, "controller did not finish the scoop"};
  if (!rock_in_bucket) return {false, "rock not in the bucket"};
  if (!(rock_clearance_m > min_clearance_m)) return {false, "rock not lifted clear of the soil"};
  return {true, "captured"};
}

Interval Wilson95(int successes, int trials) {
  if (trials <= 0 || successes < 0 || successes > trials) throw std::invalid_argument("need 0 <= successes <= trials, trials > 0");
  const double z = 1.959963984540054, n = trials, p = successes / n;
  const double denom = 1 + z * z / n;
  const double centre = (p + z * z / (2 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom;
  // The interval always holds p; at p = 0 (p = 1) its lower (upper) end is
  // exactly 0 (1), which roundoff in centre - half would miss by ~1e-17.
  const double low = successes == 0 ? 0.0 : std::clamp(centre - half, 0.0, p);
  const double high = successes == trials ? 1.0 : std::clamp(centre + half, p, 1.0);
  return {low, high};
}

}  // namespace rockex::campaign
