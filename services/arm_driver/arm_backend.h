// What the arm driver needs from an arm: send a servo setpoint, receive the
// measured pose. Implementations: SimBackend (rig_sim over DDS, sim_backend.h),
// LoopbackBackend (in-process dry run / tests, loopback_backend.h) and
// UrRtdeBackend (a Universal Robots arm over RTDE, ur_rtde_backend.h: lock-step
// too, the controller's data packages pacing the setpoints).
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
// A backend with lock_step() == false (an arm whose servo loop ignores our
// pacing, with asynchronous feedback) is not supported. A real arm fits the
// lock-step protocol when its feedback stream is the clock: UrRtdeBackend
// answers setpoint k with the next RTDE data package.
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
  // The driver accepted a CLEAR_FAULT: a backend that latches faults of its
  // own (ur_rtde_backend.h) unlatches them (they come back at once if the
  // condition persists). No-op for the others.
  virtual void ClearFault() {}
  // One-line events the operator should see (connected, lost, fault
  // latched), oldest first; the service logs them. None for the others.
  virtual std::vector<std::string> TakeEvents() { return {}; }
};

}  // namespace rockex::arm_driver
