// A TEST / DRY-RUN backend: no arm, no simulator. Every setpoint is answered
// at once, in-process, with feedback = the setpoint pose, on a simulated rig
// clock that starts at 0 and advances by dt_s per setpoint (so a run is
// reproducible and stamps are exact). Optionally paced at wall-clock time.
// Faults can be injected for tests.
#pragma once

#include <chrono>
#include <deque>

#include "services/arm_driver/arm_backend.h"

namespace rockex::arm_driver {

class LoopbackBackend : public ArmBackend {
 public:
  // realtime: Receive waits until dt_s of wall time passed since the setpoint.
  explicit LoopbackBackend(const ArmPose& start, bool realtime = false);

  std::string name() const override { return "loopback"; }
  bool lock_step() const override { return true; }
  void Send(const ArmSetpoint& setpoint) override;
  std::vector<ArmFeedback> Receive(std::chrono::nanoseconds timeout) override;
  bool connected() const override { return true; }

  // Test hooks: answer setpoints with fault (or not at all) from now on.
  void InjectFault(const std::string& reason) { fault_reason_ = reason; }
  void Mute(bool muted) { muted_ = muted; }
  int64_t clock_ns() const { return clock_ns_; }

 private:
  bool realtime_;
  int64_t clock_ns_ = 0;
  ArmPose pose_;
  std::deque<ArmFeedback> queue_;
  std::chrono::steady_clock::time_point due_{};
  std::string fault_reason_;
  bool muted_ = false;
};

}  // namespace rockex::arm_driver
