// The rock pose at a control step's boundary: the one definition shared by
// the estimator (the measurement at a step's end, online) and the dataset
// extractor (a training row's xi at the step's start and y at its end), so
// the model is trained on the same definition of a step as it is used on.
//
// Rule: among the frames stamped within +-tolerance of the boundary t (the
// stamp of the bucket state that bounds the step), the tracked one nearest
// t (ties: the earlier); kTrackingLost when frames are that close but none
// is tracked; kNoPose when none is that close.
//
// Tolerance: 5 ms, half the period of a 100 Hz mocap stream, so that on a
// regular stream of 100 Hz or more one frame (two at most) qualifies and no
// frame of another instant stands in for the boundary. rig_sim produces a
// frame stamped exactly at every step end (services/rig_sim/rig_core.h).
// The extractor used 50 ms before (six 120 Hz periods: a frame 40 ms off
// could be a training row's end pose), the estimator 5 ms.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <stdexcept>

namespace rockex::rig {

inline constexpr double kStepPoseToleranceS = 0.005;

enum class StepPoseKind { kFound, kTrackingLost, kNoPose };

template <class It>
struct StepPose {
  StepPoseKind kind = StepPoseKind::kNoPose;
  It pose{};  // the frame, when kFound
};

// [first, last): frames sorted by stamp. stamp_of(frame) -> int64 ns on the
// rig clock, valid_of(frame) -> tracked. Throws std::invalid_argument on a
// negative tolerance.
template <class It, class StampOf, class ValidOf>
StepPose<It> SelectStepPose(It first, It last, int64_t t_ns, int64_t tolerance_ns, StampOf stamp_of,
                            ValidOf valid_of) {
  if (tolerance_ns < 0) throw std::invalid_argument("SelectStepPose: tolerance must be >= 0");
  StepPose<It> out;
  // The first frame stamped >= t - tolerance (sorted: binary search).
  It it = first;
  for (auto n = std::distance(first, last); n > 0;) {
    const auto half = n / 2;
    It mid = std::next(it, half);
    if (stamp_of(*mid) < t_ns - tolerance_ns) {
      it = std::next(mid);
      n -= half + 1;
    } else {
      n = half;
    }
  }
  bool any_near = false;
  int64_t best = -1;
  for (; it != last && stamp_of(*it) <= t_ns + tolerance_ns; ++it) {
    any_near = true;
    if (!valid_of(*it)) continue;
    const int64_t d = std::llabs(stamp_of(*it) - t_ns);
    if (best < 0 || d < best) {
      best = d;
      out.pose = it;
    }
  }
  out.kind = best >= 0 ? StepPoseKind::kFound : (any_near ? StepPoseKind::kTrackingLost : StepPoseKind::kNoPose);
  return out;
}

}  // namespace rockex::rig
