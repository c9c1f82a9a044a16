// The 3-stage capture sequence of Fig. 3 as a pure state machine:
//   IDLE -> APPROACH (scripted: absolute move of the capture point to the
//           configured offset behind the rock, repeated until reached)
//        -> ENGAGE   (an EngagePolicy: argmin J each step for the paper's
//           controller, or a fixed push for the baseline)
//        -> SCOOP    (scripted relative moves: rotate the bucket / lift)
//        -> DONE;
//   any stage -> FAILED on: step limit, bucket fault, rock lost (tracking
//   lost for more than max_lost_steps consecutive steps), estimate or bucket
//   state stale for more than max_stale_steps consecutive steps, approach not
//   reached within approach.max_steps, or the policy's failure (rock too far).
// It never produces a motion from a stale estimate or stale bucket state: it
// returns a STOP decision with the reason. SCOOP does not need the estimate
// (the rock is usually occluded by the bucket then), only a fresh bucket state.
#pragma once

#include <limits>
#include <memory>
#include <vector>

#include "control/controller_types.h"

namespace rockex::control {

struct ApproachConfig {
  double offset_x_m = 0.08;   // target x_rb: capture point this far behind the rock (> 0: behind)
  double offset_z_m = 0.0;    // target z_rb
  double theta_b_rad = 0.0;   // bucket angle for the approach
  double tolerance_m = 0.01;  // reached when |x_rb - offset_x| and |z_rb - offset_z| are below this
  double duration_s = 4.0;    // per absolute move
  int max_steps = 4;          // absolute moves before FAILED
};

struct StageMachineConfig {
  ApproachConfig approach;
  // SCOOP: executed in order, one per step (relative moves).
  std::vector<BucketMove> scoop_moves = {
      {MoveKind::kRelative, 0.02, 0.00, 0.35, 2.0},
      {MoveKind::kRelative, 0.00, 0.05, 0.35, 2.0},
      {MoveKind::kRelative, 0.00, 0.10, 0.20, 2.0},
  };
  // The scoop's rotations are written for a bucket at the approach angle
  // (approach.theta_b_rad). ENGAGE may leave it tilted (the paper's u_b
  // includes dtheta_b), and a relative curl from a tilted bucket ends that
  // much short of closed: the rock stays on the lip. When set, the first
  // scoop move also turns the bucket by (approach.theta_b_rad - theta_b at
  // the scoop's start, from the bucket state), so every scoop ends at the
  // same absolute attitude.
  bool scoop_from_approach_attitude = true;
  // The capture test looks at the distance r_R only, so a scoop can start
  // with the rock well above or below the capture point (on disturbed soil
  // 5.5-8.6 cm above, in failed trials), and the curl then passes under it or
  // into it. With a gain g > 0 the first scoop move also moves the bucket by
  // dz = g * z_rb of the estimate the scoop started from (z_rb = rock minus
  // capture point), clamped to +-scoop_align_z_max_m: the curl starts at the
  // rock's height. 0 (the default, the paper's scoop): no change.
  double scoop_align_z_gain = 0.0;
  double scoop_align_z_max_m = 0.08;
  // Failed scoops on disturbed soil began with the rock 5-7 cm above the
  // capture point (ENGAGE had dived under it); captured ones with it 0-4.7 cm
  // above. When the capture-time estimate has z_rb > scoop_lift_above_m, the
  // scoop begins with one more move: a straight lift by z_rb -
  // scoop_lift_to_m (at most scoop_align_z_max_m, scoop_lift_duration_s), so
  // the curl meets the rock at the height of the scoops that captured it;
  // rocks at or below the threshold get the paper's scoop unchanged.
  // Infinite (the default): never.
  double scoop_lift_above_m = std::numeric_limits<double>::infinity();
  double scoop_lift_to_m = 0.02;
  double scoop_lift_duration_s = 1.0;
  // After such a lift, lifted scoops that still failed pushed the rock 10 cm
  // forward off the lip: the first scoop move advances dx (2 cm) while it
  // turns the bucket 0.68 rad. When finite, the first scoop move after a lift
  // advances scoop_lift_advance_m instead (0: curl in place); NaN (the
  // default): as written. Scoops without a lift are never changed.
  double scoop_lift_advance_m = std::numeric_limits<double>::quiet_NaN();
  int max_steps = 80;        // all stages together, before FAILED
  int max_lost_steps = 5;    // consecutive steps on a predict-only estimate
  int max_stale_steps = 3;   // consecutive STOPs for stale inputs / failed optimisation
};

// One ENGAGE step of a policy.
struct EngageOutcome {
  enum class Kind { kMove, kCaptured, kStop, kFailed };
  Kind kind = Kind::kStop;
  BucketMove move;     // for kMove
  std::string reason;
  std::optional<OptimizeResult> optimization;
};

class EngagePolicy {
 public:
  virtual ~EngagePolicy() = default;
  // Whether ENGAGE needs a fresh estimate (the baseline does not).
  virtual bool NeedsEstimate() const = 0;
  // engage_step counts ENGAGE steps from 0. The estimate in inputs is fresh
  // when NeedsEstimate().
  virtual EngageOutcome Step(const ControllerInputs& inputs, int engage_step) = 0;
};

class StageMachine final : public CaptureController {
 public:
  // Throws std::invalid_argument on a null policy or invalid config
  // (non-positive limits or durations, empty scoop, non-relative scoop moves).
  StageMachine(StageMachineConfig config, std::unique_ptr<EngagePolicy> policy);

  Decision Next(const ControllerInputs& inputs) override;
  void Reset() override;
  Stage stage() const override { return stage_; }
  const StageMachineConfig& config() const { return config_; }

 private:
  Decision Make(Stage stage, BucketMove move, std::string reason, double r_r_m);
  Decision Fail(std::string reason, double r_r_m);
  Decision Stop(std::string reason, double r_r_m);

  StageMachineConfig config_;
  std::unique_ptr<EngagePolicy> policy_;
  Stage stage_ = Stage::kIdle;
  int steps_ = 0;
  int approach_moves_ = 0;
  int engage_steps_ = 0;
  size_t scoop_index_ = 0;
  double scoop_lift_m_ = 0.0;  // > 0: the lift to send before the scoop's moves
  bool scoop_lifted_ = false;  // this scoop began with a lift
  int lost_steps_ = 0;
  int stale_steps_ = 0;
};

}  // namespace rockex::control
