// The arm driver's servo loop without DDS: moves setpoints from the core to
// a backend and feedback back, with the pacing of arm_backend.h's lock-step
// protocol. The service's main runs it between reads of its command topic;
// the UR tests run it against the fake controller.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "services/arm_driver/arm_backend.h"
#include "services/arm_driver/arm_driver_core.h"

namespace rockex::arm_driver {

class ServoLoop {
 public:
  // Waits up to the given time for something to do (the service: its
  // command waitset; a test: a short sleep).
  using IdleWait = std::function<void(std::chrono::milliseconds)>;

  ServoLoop(ArmDriverCore& core, ArmBackend& backend, IdleWait idle_wait);

  // A command to the core; an accepted CLEAR_FAULT also clears the backend's
  // latched faults (ArmBackend::ClearFault).
  SubmitResult Submit(const Command& command);

  // One pass: a pose query (once a second until the pose is known), the next
  // setpoint when one is due (paced at the servo period when stopping open
  // loop), then the feedback: waiting up to one servo period for the one a
  // setpoint awaits (a miss counts as OnMissedPeriod), else idle_wait(20 ms)
  // and whatever arrived.
  void Step();

  uint64_t setpoints() const { return setpoints_; }

 private:
  ArmDriverCore& core_;
  ArmBackend& backend_;
  IdleWait idle_wait_;
  std::chrono::nanoseconds period_;
  std::chrono::steady_clock::time_point last_query_{};
  uint64_t setpoints_ = 0;
};

}  // namespace rockex::arm_driver
