// ServoLoop (servo_loop.h).
#include "services/arm_driver/servo_loop.h"

#include <thread>

namespace rockex::arm_driver {

using Clock = std::chrono::steady_clock;

ServoLoop::ServoLoop(ArmDriverCore& core, ArmBackend& backend, IdleWait idle_wait)
    : core_(core),
      backend_(backend),
      idle_wait_(std::move(idle_wait)),
      period_(std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(core.config().servo_dt_s))) {}

SubmitResult ServoLoop::Submit(const Command& command) {
  const SubmitResult r = core_.Submit(command);
  if (r.outcome == SubmitOutcome::kAccepted && command.kind == rig::CommandKind::kClearFault) backend_.ClearFault();
  return r;
}

void ServoLoop::Step() {
  const auto now = Clock::now();
  if (!core_.ready() && now - last_query_ > std::chrono::seconds(1) && backend_.connected()) {
    backend_.Send(ArmSetpoint{});  // pose query: seq 0, dt_s 0
    last_query_ = now;
  }
  if (core_.WantsSetpoint()) {
    backend_.Send(core_.NextSetpoint());
    ++setpoints_;
    if (core_.open_loop()) std::this_thread::sleep_for(period_);
  }
  std::vector<ArmFeedback> feedback;
  if (core_.awaiting_feedback() && !core_.open_loop()) {
    feedback = backend_.Receive(period_);  // lock-step: wait for this setpoint's feedback
    if (feedback.empty()) core_.OnMissedPeriod();
  } else if (core_.WantsSetpoint()) {
    feedback = backend_.Receive(std::chrono::nanoseconds(0));
  } else {
    idle_wait_(std::chrono::milliseconds(20));
    feedback = backend_.Receive(std::chrono::nanoseconds(0));
  }
  for (const auto& f : feedback) core_.OnFeedback(f);
}

}  // namespace rockex::arm_driver
