// What a capture controller reads and decides each step (Fig. 3), with no DDS
// types: the optimizer service maps these to RockEstimate / BucketState /
// BucketCommand / ControllerState.
#pragma once

#include <limits>
#include <optional>
#include <string>

#include "control/optimizer.h"
#include "rig/messages.h"
#include "ukf/rock_state.h"

namespace rockex::control {

// The one definition is the rig message's (ControllerState.stage).
using Stage = rig::ControllerStage;
const char* ToString(Stage stage);

enum class MoveKind {
  kNone,      // no command this step (episode finished)
  kRelative,  // move by (dx, dz, dtheta) over duration_s (paper u_b)
  kAbsolute,  // move the capture point to (x, z, theta) over duration_s
  kStop,      // stop smoothly and hold
};

struct BucketMove {
  MoveKind kind = MoveKind::kNone;
  double dx_m = 0.0;        // relative: dx_b; absolute: target x (world)
  double dz_m = 0.0;        // relative: dz_b; absolute: target z (world)
  double dtheta_rad = 0.0;  // relative: dtheta_b; absolute: target theta_b
  double duration_s = 0.0;  // execution time at piecewise-constant velocity
};

struct BucketPose {
  double x_m = 0.0;  // capture point, world frame
  double z_m = 0.0;
  double theta_rad = 0.0;
};

// One step's view of the world. The service sets the flags from message ages,
// RockEstimate.stale / .updated and BucketState.mode.
struct ControllerInputs {
  bool has_estimate = false;
  ukf::RockState estimate = ukf::RockState::Zero();  // x^ = [x_rb, z_rb, theta_r, theta_b, lambda_r]
  bool estimate_stale = false;    // no valid prediction behind it (or too old)
  bool estimate_updated = true;   // false: the estimator only predicted (tracking lost)
  bool has_bucket = false;
  BucketPose bucket;
  bool bucket_stale = false;      // bucket state too old
  bool bucket_fault = false;      // arm driver reports FAULT / HOLDING
};

struct Decision {
  Stage stage = Stage::kIdle;     // the stage after this decision
  BucketMove command;             // kStop when the inputs cannot be acted on
  std::string reason;             // why (always set)
  int step = 0;                   // control steps taken in this episode (after this one)
  double r_r_m = std::numeric_limits<double>::quiet_NaN();  // hypot(x_rb, z_rb) of the estimate used
  std::optional<OptimizeResult> optimization;  // set on ENGAGE steps that ran the optimizer
};

// A capture controller: the model-based stage machine or the scripted
// baseline, so campaigns can compare them. Next() is pure given the
// controller's own state: no I/O, no clock.
class CaptureController {
 public:
  virtual ~CaptureController() = default;
  virtual Decision Next(const ControllerInputs& inputs) = 0;
  virtual void Reset() = 0;  // back to kIdle for a new episode
  virtual Stage stage() const = 0;
};

}  // namespace rockex::control
