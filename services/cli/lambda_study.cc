// Fig. 6 statistics of the rock-length estimate.
#include "cli/lambda_study.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "ukf/rock_state.h"

namespace rockex::cli {

LambdaTrial TrialFromEstimates(const std::vector<rig::RockEstimate>& estimates, std::string rock_id, double true_length_m) {
  LambdaTrial t;
  t.rock_id = std::move(rock_id);
  t.true_length_m = true_length_m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  bool started = false;
  for (const rig::RockEstimate& e : estimates) {
    if (!started) {
      if (e.step != 0 || e.stale) continue;
      started = true;
    }
    const auto k = static_cast<std::size_t>(e.step);
    if (k + 1 < t.length_m.size()) continue;  // an older step after a newer one: ignore
    if (k + 1 == t.length_m.size()) {         // the same step again: the later one wins
      t.length_m.pop_back();
      t.length_variance.pop_back();
      t.nis.pop_back();
    }
    while (t.length_m.size() < k) {  // skipped steps: hold the last value
      t.length_m.push_back(t.length_m.back());
      t.length_variance.push_back(t.length_variance.back());
      t.nis.push_back(nan);
    }
    if (e.stale && !t.length_m.empty()) {
      t.length_m.push_back(t.length_m.back());
      t.length_variance.push_back(t.length_variance.back());
    } else {
      t.length_m.push_back(e.mean(ukf::kLambdaR));
      t.length_variance.push_back(e.covariance(ukf::kLambdaR, ukf::kLambdaR));
    }
    // NIS of every GP-UKF update, gated ones included (the initialisation,
    // re-anchors and predict-only steps report 0).
    t.nis.push_back(k > 0 && !e.stale && e.nis > 0.0 ? e.nis : nan);
  }
  return t;
}

std::vector<LambdaStepStats> LambdaStatsPerStep(const std::vector<LambdaTrial>& trials) {
  std::size_t steps = 0;
  for (const LambdaTrial& t : trials) {
    if (t.length_variance.size() != t.length_m.size() || t.nis.size() != t.length_m.size()) {
      throw std::invalid_argument("LambdaStatsPerStep: a trial's vectors differ in length");
    }
    steps = std::max(steps, t.length_m.size());
  }
  std::vector<LambdaStepStats> out;
  for (std::size_t k = 0; k < steps; ++k) {
    LambdaStepStats s;
    s.step = static_cast<int>(k);
    double sum = 0.0, sum_sd = 0.0;
    for (const LambdaTrial& t : trials) {
      if (k >= t.length_m.size()) continue;
      ++s.trials;
      sum += t.length_m[k];
      sum_sd += std::sqrt(std::max(0.0, t.length_variance[k]));
    }
    s.mean_m = sum / s.trials;
    s.mean_filter_sd_m = sum_sd / s.trials;
    double ss = 0.0;
    for (const LambdaTrial& t : trials) {
      if (k < t.length_m.size()) ss += (t.length_m[k] - s.mean_m) * (t.length_m[k] - s.mean_m);
    }
    s.sd_m = s.trials > 1 ? std::sqrt(ss / (s.trials - 1)) : 0.0;
    out.push_back(s);
  }
  return out;
}

}  // namespace rockex::cli
