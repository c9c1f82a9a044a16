// One capture trial's record, made from the rig's messages by their rig
// stamps alone: which ground-truth samples form its trajectory, which one
// judges it, which estimate gives its length estimate, the controller's
// stage at each sample, and the counters of what should not happen. The
// same messages give the same record in any interleaving and at any delay,
// so a campaign's trials.csv and trajectories.csv depend on the rig's
// outputs, not on when a busy machine delivered them. No I/O; the messages
// are the IDL's own structs (no DDS call is made).
//
// Rules (all on the rig clock):
//  - Only messages of `episode` count.
//  - The final rig time T is the stamp of the controller's last decision
//    (DONE or FAILED): the bucket state it decided on, i.e. the end of the
//    last completed command. The verdict's truth is the first sample
//    stamped >= T (rig_sim publishes one at the end of every command, see
//    GroundTruth.at_rest); complete() waits for it.
//  - The length estimate is that of the estimate for the highest command id
//    the controller issued in the episode (the step its last decision used,
//    or the final STOP's); complete() waits for it too.
//  - Trajectory: the periodic (not at-rest) samples stamped before T, thinned
//    to at least keep_every_s apart from the first (a regular time grid for
//    Fig. 8), then the verdict's sample.
//  - A sample's stage is that of the newest decision stamped at or before it
//    (decisions of one writer arrive in order; ties keep the later one).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "estimation.h"
#include "rig.h"

namespace rockex::campaign {

// What should not happen in a healthy rig, per trial, from the estimator's
// and the controller's own notes (idl/estimation.idl EstimateNote,
// DecisionNote), plus what the record itself had to wait out.
struct TrialCounters {
  int estimates = 0;
  int no_pose = 0;          // ESTIMATE_NO_POSE: step-end frame missing after the wait
  int tracking_lost = 0;    // ESTIMATE_TRACKING_LOST
  int gated = 0;            // ESTIMATE_GATED (the model, not the machine: informative)
  int not_initialised = 0;  // ESTIMATE_NOT_INITIALISED and ESTIMATE_BEFORE_BEGIN
  int predict_failed = 0;   // ESTIMATE_PREDICT_FAILED
  int command_unseen = 0;   // estimates whose command never reached the estimator
  int syncs = 0;            // DECISION_SYNC (1 in a healthy trial)
  int stale_stops = 0;      // DECISION_STALE_ESTIMATE
  int timeout_stops = 0;    // DECISION_NO_ESTIMATE and DECISION_BUCKET_SILENT (wall-clock timeouts)
  int arm_faults = 0;       // DECISION_ARM_FAULT
  bool truth_late = false;  // no truth stamped at the final rig time came in time
  bool estimate_late = false;  // no estimate of the last command came in time
  // "key=value" pairs, every key always present, space separated.
  std::string ToString() const;
  // Counters that mean the run was disturbed (not the model's doing): all
  // but estimates, gated and syncs == 1.
  bool Anomalous() const;
};

struct TrajectoryPoint {
  double t_s = 0;  // rig time since the episode's first truth sample
  rockex_ControllerStage stage = rockex_STAGE_IDLE;
  rockex_GroundTruth truth{};
};

class TrialRecord {
 public:
  // keep_every_s > 0; throws std::invalid_argument otherwise.
  explicit TrialRecord(uint32_t episode, double keep_every_s = 0.05);

  void OnTruth(const rockex_GroundTruth& truth);
  void OnDecision(const rockex_ControllerState& decision);
  void OnEstimate(const rockex_RockEstimate& estimate);

  // The controller's last decision (DONE or FAILED) has arrived.
  bool finished() const { return final_.has_value(); }
  // ... and the verdict's truth and the last command's estimate have.
  bool complete() const;
  // Marks what complete() still waits for as late (the caller gave up).
  void GiveUp();

  // Valid once finished().
  bool done() const;                     // DONE (not FAILED)
  const rockex_ControllerState& final_decision() const { return *final_; }
  // The verdict's truth sample; nullopt when none came (or not finished).
  std::optional<rockex_GroundTruth> final_truth() const;
  // mean[4] of the last command's estimate (else the newest estimate's); NaN without any.
  double length_estimate_m() const;
  std::vector<TrajectoryPoint> Trajectory() const;
  // The decisions' counters, and the estimates' for this episode's commands.
  TrialCounters counters() const;
  // The model versions (ModelStatus.model_version, +1 per hot swap) that
  // this episode's estimates were predicted with, e.g. "1", "2", "1-2" for
  // a swap during the trial; "" without estimates. The trial's model.
  std::string model_versions() const;
  uint32_t episode() const { return episode_; }

 private:
  rockex_ControllerStage StageAt(int64_t stamp_ns) const;

  uint32_t episode_;
  int64_t keep_every_ns_;
  std::map<int64_t, rockex_GroundTruth> truth_;  // by stamp (rig_sim publishes one per rig time)
  std::vector<rockex_ControllerState> decisions_;  // in arrival (= issue) order
  std::optional<rockex_ControllerState> final_;
  struct EstimateInfo {
    double length_m = 0;
    rockex_EstimateNote note = rockex_ESTIMATE_UPDATED;
    bool command_seen = true;
    uint32_t model_version = 0;
  };
  uint64_t last_command_ = 0;
  std::map<uint64_t, EstimateInfo> estimates_;  // by command id (RockEstimate has no episode)
  TrialCounters counters_;  // the decisions' part
};

}  // namespace rockex::campaign
