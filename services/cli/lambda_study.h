// The paper's Fig. 6 statistics (Sec. VI.B): the rock-length estimate
// lambda_r of many trials of random forward motion, summarised per step as
// the mean and standard deviation across trials, with the filter's own
// standard deviation beside it. Pure arithmetic over estimates; the trials
// come from `rockex lambda-study` (recordings through EstimateRecording).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "rig/messages.h"

namespace rockex::cli {

// One trial: the estimates of one episode, indexed by step (0 = the prior).
struct LambdaTrial {
  std::string rock_id;
  double true_length_m = 0.0;
  std::vector<double> length_m;         // lambda_r mean after step k
  std::vector<double> length_variance;  // its filter variance (m^2)
  std::vector<double> nis;              // NIS of step k's update (also a gated one); NaN without one and at step 0
};

// The trial of one episode's estimates, in order: the run from the first
// initialising estimate (step 0, not stale) onward, one entry per step
// (a later estimate of the same step replaces the earlier; a skipped step
// repeats the previous value with NaN NIS). Stale estimates keep the last
// value. Empty length_m when the episode never initialised.
LambdaTrial TrialFromEstimates(const std::vector<rig::RockEstimate>& estimates, std::string rock_id, double true_length_m);

struct LambdaStepStats {
  int step = 0;
  int trials = 0;                 // trials that reached this step
  double mean_m = 0.0;            // mean of lambda_r across them
  double sd_m = 0.0;              // sample standard deviation across them (n - 1; 0 for one trial)
  double mean_filter_sd_m = 0.0;  // mean of the filter's sqrt(Var lambda_r)
};

// Per-step statistics of the trials of one rock, steps 0 .. longest - 1.
// Throws std::invalid_argument when a trial's vectors differ in length.
std::vector<LambdaStepStats> LambdaStatsPerStep(const std::vector<LambdaTrial>& trials);

}  // namespace rockex::cli
