// End-of-step rock pose selection.
#include "estimator/pose_selector.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include "rig/step_sampler.h"

namespace rockex::estimator {

PoseBuffer::PoseBuffer(int64_t window_ns) : window_ns_(window_ns) {
  if (window_ns <= 0) throw std::invalid_argument("PoseBuffer: window must be > 0");
}

void PoseBuffer::Add(const rig::RockPose& pose) {
  auto it = std::upper_bound(poses_.begin(), poses_.end(), pose.stamp_ns,
                             [](int64_t t, const rig::RockPose& p) { return t < p.stamp_ns; });
  poses_.insert(it, pose);
  const int64_t oldest = poses_.back().stamp_ns - window_ns_;
  while (!poses_.empty() && poses_.front().stamp_ns < oldest) poses_.pop_front();
}

void PoseBuffer::DropBefore(int64_t t_ns) {
  while (!poses_.empty() && poses_.front().stamp_ns < t_ns) poses_.pop_front();
}

bool PoseBuffer::HasAtOrAfter(int64_t t_ns) const { return !poses_.empty() && poses_.back().stamp_ns >= t_ns; }

PoseSelection SelectStepEndPose(const PoseBuffer& buffer, int64_t t_ns, int64_t tolerance_ns) {
  if (tolerance_ns < 0) throw std::invalid_argument("SelectStepEndPose: tolerance must be >= 0");
  PoseSelection out;
  const auto& poses = buffer.poses();
  const auto sel = rig::SelectStepPose(
      poses.begin(), poses.end(), t_ns, tolerance_ns, [](const rig::RockPose& p) { return p.stamp_ns; },
      [](const rig::RockPose& p) { return p.tracking_valid; });
  if (sel.kind == rig::StepPoseKind::kFound) {
    out.pose = *sel.pose;
    out.kind = PoseSelection::Kind::kFound;
  } else if (sel.kind == rig::StepPoseKind::kTrackingLost) {
    out.kind = PoseSelection::Kind::kTrackingLost;
    out.reason = "tracking lost at the step end";
  } else {
    out.kind = PoseSelection::Kind::kNoPose;
    out.reason = "no rock pose within " + std::to_string(tolerance_ns / 1000) + " us of the step end";
  }
  return out;
}

}  // namespace rockex::estimator
