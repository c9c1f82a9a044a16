// The arm driver's logic without DDS or clocks: bucket commands in, servo
// setpoints out, feedback in, BucketState snapshots out. The service's main
// only moves these between DDS, the backend and this class.
//
// Protocol with the backend (lock-step, see arm_backend.h): after each
// setpoint the core waits for the feedback with the same seq before it
// produces the next one (WantsSetpoint() is false meanwhile). The caller
// reports every servo period that passes without it (OnMissedPeriod); after
// more than feedback_stale_periods of them, or on a feedback with fault set,
// or on a tracking error, the core stops smoothly along the path (setpoints
// then no longer wait for feedback, and the caller paces them at the servo
// period) and ends in HOLDING with the reason, until CLEAR_FAULT.
//
// Command policy (Submit), in this order:
//  - id <= the last id seen from the same writer: ignored (duplicate), no
//    state change; id 0 is refused (0 means "none" in BucketState).
//  - STOP is always honoured, even stale or while stopping: it only ever
//    slows the bucket down.
//  - older than max_command_age_s on the rig clock (or that far in its
//    future): refused.
//  - RELATIVE/ABSOLUTE: refused with a reason when a value is not finite,
//    the pose is not known yet, the driver is busy (MOVING/STOPPING; commands
//    are not queued: the control loop is event driven and an overlap is a
//    bug upstream), HOLDING after a fault, the duration exceeds
//    max_duration_s, the target leaves the workspace box, or the move needs
//    more velocity or acceleration than the limits allow. A too-fast command
//    is refused, not slowed down: the GP model and the estimator assume the
//    step was executed as commanded over duration_s, so a silently stretched
//    step would corrupt the data; the refusal tells the operator that the
//    controller's dL_max and the arm limits disagree.
//  - CLEAR_FAULT: HOLDING -> IDLE (re-syncing the held pose to the last
//    measured one); a no-op when IDLE; refused while moving.
// A refused command sets last_rejected_command_id and reason.
//
// Published snapshots (TakeStates): on every mode change, on every
// completion (pose and stamp from the feedback that acknowledged the last
// setpoint: the measurement at the end of the step), on every refusal, on the
// first pose report, and every state_every_steps acknowledged setpoints while
// moving.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "services/arm_driver/arm_types.h"
#include "services/arm_driver/trajectory.h"

namespace rockex::arm_driver {

struct DriverConfig {
  ArmLimits limits;
  Workspace workspace;
  double servo_dt_s = 0.008;           // 125 Hz
  double max_command_age_s = 0.5;      // rig clock
  double max_duration_s = 30.0;
  int feedback_stale_periods = 125;    // > this many servo periods without feedback: stop
  int state_every_steps = 10;          // BucketState while moving
  double max_tracking_error_m = 0.05;  // |feedback - setpoint| per linear axis
  double max_tracking_error_rad = 0.1;
};

enum class SubmitOutcome { kAccepted, kRejected, kIgnored };

struct SubmitResult {
  SubmitOutcome outcome = SubmitOutcome::kAccepted;
  std::string reason;  // for kRejected and kIgnored
};

class ArmDriverCore {
 public:
  // Throws std::invalid_argument on non-positive limits, servo period,
  // max age or duration, stale periods < 1, state_every_steps < 1, an empty
  // workspace or non-positive tracking tolerances.
  explicit ArmDriverCore(const DriverConfig& config);

  // The pose is known (a feedback has arrived).
  bool ready() const { return ready_; }

  SubmitResult Submit(const Command& command);
  // Stops smoothly (as a STOP without an id), e.g. on shutdown.
  void RequestStop(const std::string& reason);

  // A setpoint should be sent now.
  bool WantsSetpoint() const;
  // The next setpoint (seq assigned here, from 1). Precondition: WantsSetpoint().
  ArmSetpoint NextSetpoint();
  // Waiting for feedback on the last setpoint.
  bool awaiting_feedback() const { return awaiting_; }
  // Stopping without feedback: setpoints do not wait, the caller paces them.
  bool open_loop() const { return feedback_stale_ && busy(); }
  // Moving or stopping (setpoints still to come or unacknowledged).
  bool busy() const { return state_.mode == rig::BucketMode::kMoving || state_.mode == rig::BucketMode::kStopping; }

  // Feedback from the backend. seq 0: a pose report (adopted as the held pose
  // when idle or holding; while busy it is a fault; with its fault flag set
  // while idle, IDLE -> HOLDING with the reason). seq of the outstanding
  // setpoint: acknowledges it. Any other seq is ignored (but its fault flag
  // is honoured).
  void OnFeedback(const ArmFeedback& feedback);
  // One servo period passed while awaiting feedback.
  void OnMissedPeriod();

  const DriverState& state() const { return state_; }
  // Snapshots to publish, oldest first; clears the queue.
  std::vector<DriverState> TakeStates();
  const DriverConfig& config() const { return config_; }
  // The held (commanded) pose: where the setpoints leave the bucket.
  const ArmPose& held_pose() const { return traj_.current(); }
  uint64_t ignored_commands() const { return ignored_; }

 private:
  SubmitResult Reject(const Command& c, std::string reason);
  SubmitResult Complete(const Command& c);
  void BeginStop(const std::string& reason, bool fault);
  void Finish();  // the last setpoint of a move or stop is acknowledged (or stale)
  void SetMode(rig::BucketMode m);
  void Snapshot() { pending_.push_back(state_); }

  DriverConfig config_;
  TrajectoryGenerator traj_;
  DriverState state_;
  std::vector<DriverState> pending_;
  std::map<uint64_t, uint64_t> last_id_by_writer_;
  bool ready_ = false;
  uint64_t next_seq_ = 1;
  bool awaiting_ = false;
  ArmSetpoint outstanding_;
  int missed_periods_ = 0;
  bool feedback_stale_ = false;
  bool fault_stop_ = false;        // the current stop ends in HOLDING
  uint64_t stop_command_id_ = 0;   // the STOP being executed (completed at standstill)
  int steps_since_state_ = 0;
  uint64_t ignored_ = 0;
};

}  // namespace rockex::arm_driver
