// Which rock pose belongs to the end of a control step: the update must use
// the mocap frame stamped at the step's completion (BucketState.stamp_ns of
// the completion), never an older or a newer one. Mocap frames can arrive
// after the completion (a slower network path, a busy bridge), so the
// estimator buffers them and waits (bounded) for the first frame stamped at
// or after the completion; then the frame closest to the completion stamp
// within +-tolerance is used (tolerance ~ half a mocap period, so exactly one
// frame qualifies on a regular stream).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "rig/messages.h"

namespace rockex::estimator {

// Rock poses ordered by stamp, keeping a window of the rig clock.
class PoseBuffer {
 public:
  // window_ns > 0: poses older than (newest stamp - window_ns) are dropped.
  // Throws std::invalid_argument otherwise.
  explicit PoseBuffer(int64_t window_ns);
  void Add(const rig::RockPose& pose);  // any arrival order
  void Clear() { poses_.clear(); }
  // Drops the poses stamped before t_ns (keeps those at or after it).
  void DropBefore(int64_t t_ns);
  const std::deque<rig::RockPose>& poses() const { return poses_; }
  // A pose stamped at or after t_ns has arrived.
  bool HasAtOrAfter(int64_t t_ns) const;

 private:
  int64_t window_ns_;
  std::deque<rig::RockPose> poses_;
};

struct PoseSelection {
  enum class Kind {
    kFound,         // `pose` is the measurement at the step end
    kTrackingLost,  // frames near the step end exist but none has valid tracking
    kNoPose,        // no frame within the tolerance of the step end
  };
  Kind kind = Kind::kNoPose;
  std::optional<rig::RockPose> pose;
  std::string reason;  // for kTrackingLost / kNoPose
};

// The step-end pose by the project's one rule (rig/step_sampler.h: the
// tracked frame nearest t_ns within +-tolerance_ns, ties the earlier). Call
// once HasAtOrAfter(t_ns) or the wait timed out.
// Throws std::invalid_argument on tolerance_ns < 0.
PoseSelection SelectStepEndPose(const PoseBuffer& buffer, int64_t t_ns, int64_t tolerance_ns);

}  // namespace rockex::estimator
