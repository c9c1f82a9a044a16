// What the arm driver needs from an arm: send a servo setpoint, receive the
// measured pose. Implementations: SimBackend (rig_sim over DDS, sim_backend.h),
// LoopbackBackend (in-process dry run / tests, loopback_backend.h); a real arm
// (e.g. a UR over RTDE) would be a third one.
//
// The lock-step protocol (what rig_sim implements on ArmSetpoint/ArmFeedback):
//  - ArmSetpoint seq k >= 1, dt_s = the servo period (fixed, e.g. 0.008 s): move
//    the bucket to (x, z, theta) over dt_s (velocity = the constant velocity
//    that gets there from setpoint k-1), advance physics by dt_s, then answer
//    ONE ArmFeedback with seq = k, the rig clock after the step, the measured
//    pose, and fault/reason. The driver sends k+1 only after feedback k.
//  - ArmSetpoint seq 0, dt_s = 0 (pose fields 0): a pose query. Do not move, do
//    not advance physics; answer ArmFeedback seq 0 with the current pose and
//    clock. The driver sends it at start-up until answered.
//  - Unsolicited ArmFeedback seq 0: "the bucket is here now" (after a sim
//    reset). Adopted when the driver is idle or holding; while moving it is
//    a fault (the driver stops and holds).
//  - If feedback k does not come within feedback_stale_periods servo periods
//    of wall time, the driver stops open loop (setpoints paced at the servo
//    period, not waiting) and holds; a late feedback with an old seq is ignored.
//
// A real-arm backend would return lock_step() == false: the arm runs its own
// wall-clock servo loop, and the driver would send a setpoint every period
// and accept asynchronous feedback (not implemented yet: the service refuses
// such a backend).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "services/arm_driver/arm_types.h"

namespace rockex::arm_driver {

class ArmBackend {
 public:
  virtual ~ArmBackend() = default;
  virtual std::string name() const = 0;
  // The arm advances only on setpoints (simulation): see above.
  virtual bool lock_step() const = 0;
  // Sends one setpoint (or a pose query: seq 0, dt_s 0). Does not block long.
  virtual void Send(const ArmSetpoint& setpoint) = 0;
  // Feedback received so far, waiting up to `timeout` for the first one.
  virtual std::vector<ArmFeedback> Receive(std::chrono::nanoseconds timeout) = 0;
  // Something is listening to our setpoints (DDS matched; always for in-process).
  virtual bool connected() const = 0;
};

}  // namespace rockex::arm_driver
