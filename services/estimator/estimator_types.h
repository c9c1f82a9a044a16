// Plain data the estimator core exchanges with its service and the offline
// `rockex estimate`: mirrors of idl/rig.idl (RockPose, BucketState,
// BucketCommand, EpisodeEvent) and idl/estimation.idl (RockEstimate) without
// DDS, so the logic is tested without a network. SI units, radians; *_ns on
// the rig clock.
#pragma once

#include <cstdint>
#include <string>

#include "ukf/rock_state.h"

namespace rockex::estimator {

struct RockPoseSample {
  int32_t body_id = 0;
  int64_t stamp_ns = 0;
  double x_m = 0.0;  // rock centroid, world
  double z_m = 0.0;
  double theta_rad = 0.0;
  bool tracking_valid = true;
};

enum class BucketMode { kIdle, kMoving, kStopping, kHolding, kFault };  // = rockex_BucketMode order

struct BucketStateSample {
  int64_t stamp_ns = 0;
  double x_m = 0.0;  // capture point, world
  double z_m = 0.0;
  double theta_rad = 0.0;
  BucketMode mode = BucketMode::kIdle;
  uint64_t active_command_id = 0;
  uint64_t last_completed_command_id = 0;
  uint64_t last_rejected_command_id = 0;
  std::string reason;
};

enum class CommandKind { kRelative, kAbsolute, kStop, kClearFault };  // = rockex_CommandKind order

struct BucketCommandSample {
  uint64_t command_id = 0;
  CommandKind kind = CommandKind::kRelative;
  double dx_m = 0.0;  // RELATIVE: dx_b; ABSOLUTE: target x
  double dz_m = 0.0;
  double dtheta_rad = 0.0;
  double duration_s = 0.0;
  int64_t issued_ns = 0;
};

struct EpisodeEventSample {
  uint32_t episode = 0;
  bool begin = true;  // false: EPISODE_END
  int64_t stamp_ns = 0;
};

// = rockex_EstimateNote order (idl/estimation.idl says what each means).
enum class EstimateNote {
  kUpdated,
  kInitialised,
  kNotInitialised,
  kBeforeBegin,
  kNoPose,
  kTrackingLost,
  kGated,
  kOutsideDomain,
  kMotionUnknown,
  kPredictFailed,
  kUpdateFailed
};

// RockEstimate after one step (see idl/estimation.idl).
struct Estimate {
  int64_t stamp_ns = 0;     // stamp of the measurement used (step end when none)
  uint64_t step = 0;        // steps of this episode, 0 = the initialisation
  uint64_t command_id = 0;  // the command whose step this follows
  uint32_t episode = 0;
  ukf::RockState mean = ukf::RockState::Zero();
  ukf::RockCovariance covariance = ukf::RockCovariance::Zero();
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();
  double nis = 0.0;         // 0 when not updated
  bool updated = false;     // a measurement was fused
  bool stale = false;       // no valid prediction behind it: do not act
  std::string model_server_id;
  uint32_t model_version = 0;
  std::string reason;
  EstimateNote note = EstimateNote::kUpdated;
  bool command_seen = true;  // false: u came from the measured bucket motion
};

}  // namespace rockex::estimator
