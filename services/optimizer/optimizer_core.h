// The optimizer service's logic without DDS or clocks: the capture
// controller (control::StageMachine, Fig. 3) driven by rig events, one
// command in flight at a time (ARCHITECTURE.md "How they talk").
//
// Event protocol:
//  - StartEpisode (an EpisodeEvent BEGIN that begins an episode by the
//    rules of rig/episode_tracker.h, or --start): the controller is reset and a STOP is issued as a sync step (a no-op move
//    the arm completes at once), so the estimator publishes an estimate
//    stamped now for a command of ours: the controller never starts from an
//    estimate of unknown age. The sync waits for a BucketState stamped at or
//    after the BEGIN (the arm driver has adopted the new scene's pose): a
//    STOP sent before that completes with the old scene's bucket, which the
//    estimator refuses, and whether it did depended on which of the BEGIN
//    and the rig's pose report reached which process first.
//  - Command k is in flight until BOTH the RockEstimate with command_id == k
//    and a BucketState with last_completed_command_id >= k have arrived
//    (either order). Estimates for other commands are ignored. Then
//    controller.Next() decides; its move becomes command k+1: RELATIVE
//    (dx = dL cos phi, dz = dL sin phi, dtheta), ABSOLUTE (scripted
//    approach) or STOP; a ControllerState report goes with every decision.
//  - The decision is told the estimate is stale when RockEstimate.stale, or
//    when it is older than max_estimate_age_s on the rig clock (the
//    completion BucketState's stamp); the bucket state is stale when none
//    arrived for max_bucket_silence_s of the caller's clock or it predates
//    the completion of k. A stale input always gives a STOP (the stage
//    machine fails the episode after max_stale_steps of them).
//  - Faults: BucketState HOLDING/FAULT while k is in flight, or k refused by
//    the arm (last_rejected_command_id == k) -> FAILED and STOP with the
//    reason; no estimate for k within step_timeout_s of k's completion ->
//    the decision is made with no estimate (a STOP with the reason); no
//    bucket state for max_bucket_silence_s while k executes -> a STOP for a
//    stale bucket. (The step timeout once ran from the command's issue: a
//    long approach move on a simulator slowed by a busy machine outran it.)
//  - DONE / FAILED end the episode (final ControllerState); EpisodeEvent
//    END ends it too. Nothing is issued outside an episode. A BEGIN whose
//    END came first (a campaign's END overtaking rig_sim's BEGIN) does not
//    start it: the optimizer would move the arm while the campaign resets.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/controller_types.h"
#include "rig/episode_tracker.h"
#include "rig/messages.h"

namespace rockex::optimizer {

struct OptimizerCoreConfig {
  double max_estimate_age_s = 0.5;     // rig clock, > 0
  double max_bucket_silence_s = 3.0;   // caller's clock, > 0
  double step_timeout_s = 15.0;        // caller's clock, > 0: no estimate this long after the step's completion
  uint64_t first_command_id = 1;       // > 0; ids increase strictly from here
};

// ControllerState and DecisionNote are the rig messages (rig/messages.h).
using rig::ControllerState;
using rig::DecisionNote;

class OptimizerCore {
 public:
  // Throws std::invalid_argument on a null controller or an invalid config.
  OptimizerCore(std::unique_ptr<control::CaptureController> controller, OptimizerCoreConfig config);

  // now_ns: the caller's monotonic clock.
  // begin_stamp_ns: the BEGIN's rig stamp (0: --start, no reset behind it).
  void StartEpisode(uint32_t episode, int64_t now_ns, int64_t begin_stamp_ns = 0);
  // What the event did (rig/episode_tracker.h).
  rig::EpisodeChange OnEpisodeEvent(const rig::EpisodeEvent& event, int64_t now_ns);
  void OnBucketState(const rig::BucketState& state, int64_t now_ns);
  void OnEstimate(const rig::RockEstimate& estimate, int64_t now_ns);
  void Poll(int64_t now_ns);

  // Produced since the last call, in issue order.
  std::vector<rig::BucketCommand> TakeCommands();
  std::vector<ControllerState> TakeReports();

  bool active() const { return active_; }
  uint64_t in_flight() const { return in_flight_; }  // 0: none
  control::Stage stage() const { return controller_->stage(); }
  uint32_t episode() const { return episodes_.episode(); }
  const rig::EpisodeCounts& episode_counts() const { return episodes_.counts(); }

 private:
  void Begin(int64_t now_ns);  // the tracker's current episode starts here
  void TryDecide(int64_t now_ns);
  void Decide(int64_t now_ns, const std::string& why_no_estimate);
  void Fail(const std::string& reason);
  uint64_t Issue(rig::CommandKind kind, const control::BucketMove& move);
  void IssueSync();
  // The bucket state is of the current scene (see StartEpisode).
  bool BucketOfThisScene() const { return bucket_ && episodes_.InEpisode(bucket_->stamp_ns); }
  int64_t RigNow() const { return bucket_ ? bucket_->stamp_ns : 0; }

  std::unique_ptr<control::CaptureController> controller_;
  OptimizerCoreConfig config_;
  bool active_ = false;
  bool sync_pending_ = false;
  rig::EpisodeTracker episodes_;
  uint64_t next_id_;
  uint64_t in_flight_ = 0;
  std::optional<int64_t> completed_rx_ns_;  // caller's clock when command in_flight_ was seen completed
  std::optional<rig::BucketState> bucket_;
  int64_t bucket_rx_ns_ = 0;
  std::optional<rig::RockEstimate> estimate_;  // for in_flight_
  std::vector<rig::BucketCommand> commands_;
  std::vector<ControllerState> reports_;
};

}  // namespace rockex::optimizer
