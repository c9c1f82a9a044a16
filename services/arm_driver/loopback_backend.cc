// In-process loopback backend (tests, dry runs).
#include "services/arm_driver/loopback_backend.h"

#include <cmath>
#include <thread>

namespace rockex::arm_driver {

LoopbackBackend::LoopbackBackend(const ArmPose& start, bool realtime) : realtime_(realtime), pose_(start) {
  queue_.push_back(ArmFeedback{0, clock_ns_, pose_, false, {}});  // "the arm is here" at start-up
}

void LoopbackBackend::Send(const ArmSetpoint& sp) {
  if (sp.seq == 0) {
    queue_.push_back(ArmFeedback{0, clock_ns_, pose_, false, {}});
    return;
  }
  if (muted_) return;
  pose_ = sp.pose;
  clock_ns_ += std::llround(sp.dt_s * 1e9);
  queue_.push_back(ArmFeedback{sp.seq, clock_ns_, pose_, !fault_reason_.empty(), fault_reason_});
  due_ = std::chrono::steady_clock::now() +
         std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(sp.dt_s));
}

std::vector<ArmFeedback> LoopbackBackend::Receive(std::chrono::nanoseconds timeout) {
  if (queue_.empty()) {
    if (timeout.count() > 0) std::this_thread::sleep_for(timeout);
    return {};
  }
  if (realtime_) {
    const auto now = std::chrono::steady_clock::now();
    if (due_ > now) {
      if (due_ - now > timeout) {
        std::this_thread::sleep_for(timeout);
        return {};
      }
      std::this_thread::sleep_until(due_);
    }
  }
  std::vector<ArmFeedback> out(queue_.begin(), queue_.end());
  queue_.clear();
  return out;
}

}  // namespace rockex::arm_driver
