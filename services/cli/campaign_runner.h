// The capture-campaign engine behind `rockex campaign` and `rockex learn`:
// K simulated rigs (each a RigStack: rig_sim, arm driver, mocap bridge,
// estimator, optimizer, optionally a recorder) against one model server,
// started once and kept running across Run calls; each rig takes the next
// trial when it is free. A trial is a function of (condition, campaign seed,
// trial index) alone, so the results, returned and written in trial order,
// do not depend on K or on which rig ran which trial. Between runs the model
// can be hot-swapped (SwapModel) without restarting any rig service.
#pragma once

#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "campaign/plan.h"
#include "campaign/trial_record.h"
#include "util/cli.h"

namespace rockex::cli {

struct CampaignConfig {
  std::string model;               // model file the model server starts with (required unless no_spawn)
  std::string controller = "gp";   // gp | scripted
  double trial_timeout_s = 600;
  bool small_pit = false;
  bool record = false;             // a recorder per rig, MCAP under record_root[/<rig>]
  std::string cache_dir;
  bool no_spawn = false;           // the services are already running (one rig, e.g. on network namespaces)
  double rock_x_m = std::numeric_limits<double>::quiet_NaN();  // nominal; NaN: the pit's default
  double approach_offset_x_m = 0.25;
  // r_S: the rock counts as "in" the bucket (Fig. 3c) once its centre is this
  // close to the capture point (the paper gives no value). For the
  // simulator's bucket the cutting edge is 0.16 m ahead of the capture point.
  // The scripted scoop captures rocks whose centre is 0.09-0.16 m from the
  // capture point when it starts (the baseline's own successful scoops, full
  // demo), and a rock pushed through soil rarely gets closer than ~0.1 m: the
  // soil it pushes ahead of it moves it on as fast as the bucket closes (with
  // r_S = 0.07 the GP controller stalled at r_R 0.09-0.12 m in 8 of 10 demo
  // trials until the step limit). 0.13 m: inside the range the scoop takes.
  double capture_radius_m = 0.13;
  std::vector<std::string> optimizer_args;  // passed through to rockex-optimizer
  bool stop_on_fault = false;  // a dead service ends the run instead of aborting one trial
  int parallel = 1;            // rigs at once, one model server for all
  std::string log_root;        // <log_root>/<service>.log, per rig <log_root>/<rig>/ when parallel > 1
  std::string record_root;
};

struct TrialResult {
  campaign::TrialScenario scenario;
  std::string rig;                  // the rig that ran it
  std::string final_stage = "none";
  int steps = 0;
  double r_r_m = std::numeric_limits<double>::quiet_NaN();
  double length_estimate_m = std::numeric_limits<double>::quiet_NaN();
  double rock_length_m = std::numeric_limits<double>::quiet_NaN();
  bool rock_in_bucket = false;
  double clearance_m = std::numeric_limits<double>::quiet_NaN();
  campaign::Verdict verdict;
  double wall_s = 0;
  std::string reason;
  bool reset_failed = false;  // the trial never started: a setup problem, not a capture failure
  std::string aborted;        // the service that died during the trial ("": none)
  std::string model_versions; // campaign::TrialRecord::model_versions
  campaign::TrialCounters counters;
  std::vector<campaign::TrajectoryPoint> trajectory;  // Fig. 8
};

struct RunSummary {
  std::vector<TrialResult> trials;  // the finished ones, in trial order
  int ran = 0, successes = 0, aborted = 0, anomalous = 0;
  std::vector<std::string> aborted_services;
  int exit_code = 0;                // 0, or 1 when a rig could not go on (the trials so far are kept)
};

class CampaignRunner {
 public:
  // Starts the model server and the rigs and waits for each to say ready.
  // Throws std::runtime_error naming what failed.
  CampaignRunner(CampaignConfig config, const util::CommonOptions& common);
  ~CampaignRunner();
  CampaignRunner(const CampaignRunner&) = delete;
  CampaignRunner& operator=(const CampaignRunner&) = delete;

  // Runs trials 0..trials-1 of (condition, seed), printing a progress line
  // per trial; writes <out>/trials.csv and <out>/trajectories.csv (in trial
  // order at the end, in finishing order meanwhile).
  RunSummary Run(campaign::Condition condition, int trials, uint64_t seed, const std::filesystem::path& out);

  // Hot swap: the model server loads `model_path` (a path it can read)
  // while it keeps answering; returns once its ModelStatus names the new
  // model, with that model's version. false and `why` when the server
  // refused (the old model keeps serving) or did not answer.
  bool SwapModel(const std::string& model_path, uint32_t& version, std::string& why);

  std::vector<std::string> rig_names() const;
  // Where each rig's recorder writes (empty without record).
  std::vector<std::filesystem::path> record_dirs() const;
  const CampaignConfig& config() const { return config_; }

 private:
  struct Impl;
  CampaignConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rockex::cli
