// The rig's DDS messages as the cores see them: one plain struct or enum per
// type of idl/rig.idl and idl/estimation.idl that a core uses, field for
// field, without DDS (so the cores are tested without a network). The IDL is
// the schema; units, ranges and meanings are written there, not repeated
// here. Enumerators are in the IDL's order: common/dds/rig_convert.h maps
// them by value and its round-trip tests check every one.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace rockex::rig {

// RockPose (rig.idl). SI units, radians; stamp_ns on the rig clock.
struct RockPose {
  int32_t body_id = 0;
  int64_t stamp_ns = 0;
  uint64_t frame_number = 0;
  double x_m = 0.0;  // rock centroid, world
  double z_m = 0.0;
  double theta_rad = 0.0;  // about world y, (-pi, pi]
  double mean_error_m = 0.0;
  bool tracking_valid = true;  // false: the pose is the last good one (NaN before the first)
};

// BucketMode (rig.idl).
enum class BucketMode { kIdle, kMoving, kStopping, kHolding, kFault };
// "IDLE", "MOVING", ...
const char* ToString(BucketMode mode);

// BucketState (rig.idl), at the capture point.
struct BucketState {
  int64_t stamp_ns = 0;
  double x_m = 0.0;
  double z_m = 0.0;
  double theta_rad = 0.0;
  double vx_mps = 0.0;
  double vz_mps = 0.0;
  double omega_radps = 0.0;
  BucketMode mode = BucketMode::kIdle;
  uint64_t active_command_id = 0;  // 0 when none
  uint64_t last_completed_command_id = 0;
  uint64_t last_rejected_command_id = 0;
  std::string reason;
};

// CommandKind (rig.idl).
enum class CommandKind { kRelative, kAbsolute, kStop, kClearFault };
// "RELATIVE", "ABSOLUTE", "STOP", "CLEAR_FAULT"
const char* ToString(CommandKind kind);

// BucketCommand (rig.idl). RELATIVE: (dx_m, dz_m, dtheta_rad) is u_b;
// ABSOLUTE: the target pose.
struct BucketCommand {
  uint64_t command_id = 0;
  CommandKind kind = CommandKind::kRelative;
  double dx_m = 0.0;
  double dz_m = 0.0;
  double dtheta_rad = 0.0;
  double duration_s = 0.0;
  int64_t issued_ns = 0;
  std::string source;
};

// EpisodeEventKind, EpisodeEvent (rig.idl).
enum class EpisodeEventKind { kBegin, kEnd };

struct EpisodeEvent {
  uint32_t episode = 0;
  EpisodeEventKind kind = EpisodeEventKind::kBegin;
  int64_t stamp_ns = 0;
  std::string scenario;
  std::string rock_id;
  double rock_length_m = 0.0;
  uint64_t seed = 0;
  std::string outcome;  // END only
  bool begin() const { return kind == EpisodeEventKind::kBegin; }
};

// EstimateNote (estimation.idl).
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

// RockEstimate (estimation.idl): x = [x_rb, z_rb, theta_r, theta_b, lambda_r]
// (ukf/rock_state.h), Sigma its covariance, the innovation z - h(x_pred).
struct RockEstimate {
  int64_t stamp_ns = 0;     // stamp of the measurement used (step end when none)
  uint64_t step = 0;        // steps of this episode, 0 = the initialisation
  uint64_t command_id = 0;  // the command whose step this follows
  uint32_t episode = 0;     // not on the wire: the estimator's own bookkeeping
  Eigen::Matrix<double, 5, 1> mean = Eigen::Matrix<double, 5, 1>::Zero();
  Eigen::Matrix<double, 5, 5> covariance = Eigen::Matrix<double, 5, 5>::Zero();
  Eigen::Vector3d innovation = Eigen::Vector3d::Zero();
  double nis = 0.0;      // 0 when not updated
  bool updated = false;  // a measurement was fused
  bool stale = false;    // no valid prediction behind it: do not act
  std::string model_server_id;
  uint32_t model_version = 0;
  std::string reason;
  EstimateNote note = EstimateNote::kUpdated;
  bool command_seen = true;  // false: u came from the measured bucket motion
};

// ControllerStage (estimation.idl): the capture controller's stage (Fig. 3);
// control::Stage is this enum.
enum class ControllerStage { kIdle, kApproach, kEngage, kScoop, kDone, kFailed };

// DecisionNote (estimation.idl).
enum class DecisionNote { kController, kSync, kStaleEstimate, kNoEstimate, kBucketSilent, kArmFault, kEpisodeEnd };

// ControllerState (estimation.idl): one per optimizer decision.
struct ControllerState {
  int64_t stamp_ns = 0;  // rig clock (the bucket state the decision used)
  uint32_t episode = 0;
  ControllerStage stage = ControllerStage::kIdle;
  uint32_t step = 0;
  uint64_t command_id = 0;  // the command issued with this decision (0: none)
  double phi_rad = 0.0, dl_m = 0.0, dtheta_rad = 0.0;
  Eigen::Vector3d predicted_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_variance = Eigen::Vector3d::Zero();
  double cost = 0.0;
  double r_r_m = 0.0;
  uint32_t round_trips = 0;
  std::string reason;
  DecisionNote note = DecisionNote::kController;
};

}  // namespace rockex::rig
