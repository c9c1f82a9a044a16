// The simulated rig's logic without DDS or sockets: servo setpoints in,
// arm feedback, ground truth and mocap frames out; scenario resets. The
// service's main only moves these between DDS, UDP and this class.
//
// Lock-step protocol (services/arm_driver/arm_backend.h is the other side):
//  - Setpoint seq >= 1: the bucket capture point is driven to (x, z, theta)
//    over dt_s (sim::World::Step; the velocity fields are not used: the
//    world moves at the constant velocity that lands on the target), the rig
//    clock advances by dt_s (rounded to whole ns), and exactly one Feedback
//    answers it: seq = the setpoint's, stamp = rig clock after the step,
//    pose = the world's bucket pose after the step.
//  - Refused setpoints (fault = true, reason set): a pose or dt_s that is not
//    finite or dt_s outside (0, 1] (nothing moves, the clock stays), or a
//    target further than max_step_m (Euclidean, x-z) or max_step_rad from
//    the bucket's current pose (the bucket holds still for dt_s: physics and
//    clock advance, so the rig keeps time with the driver). Kinematic
//    buckets are not stopped by the pit, so a jump would blast the grains;
//    this guard keeps a bad driver from wrecking a run.
//  - A setpoint marked last (the end of a command or a stop): the step's
//    outcome also carries a mocap frame and a GroundTruth (at_rest) stamped
//    at its end, unless the step made them already, so the estimator's
//    step-end pose and the campaign's verdict sample exist for every command
//    whatever the wall-clock pacing of the next one.
//  - Setpoint seq 0 (the driver's pose query, dt_s 0): nothing moves; the
//    answer is PoseReport() (seq 0, current pose and clock).
//  - Reset: the bucket jumps to its start pose (the one allowed jump); the
//    outcome carries an unsolicited seq 0 Feedback with the new pose, which
//    the service publishes so an idle driver adopts it (a moving driver
//    treats it as a fault and holds: do not reset mid-command). Until the
//    driver has adopted it, a setpoint that continues the pre-reset pose
//    (within max_step of it, but a jump from the new one) was in flight
//    across the reset: it is answered with PoseReport() again (seq 0, no
//    step, no fault) instead of being refused as a jump.
//
// Rig clock: int64 ns, starts at 0, advances only with steps; a reset does
// not advance it (World time restarts at 0 on Reset, the rig clock does
// not), so stamps are monotonic across episodes and a reset's outputs carry
// the stamp of the last step before it.
//
// Ground truth: after every truth_every_steps-th step of an episode, right
// after each reset and at the end of every command (a setpoint marked last),
// at most once per rig time (TruthOut::stamp_ns = rig clock).
//
// Soil profile (for the live view and recordings, never the controller):
// right after each reset and at the end of every command, the surface at
// kSoilProfilePoints sample points spread evenly over the pit (the centres of
// equal bins from the rear wall to the front), sim::World::SurfaceProfile.
// Reading it moves nothing: the physics is the same with or without it.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "natnet/frame.h"
#include "rig/arm_link.h"
#include "rig/messages.h"
#include "services/rig_sim/mocap_stream.h"
#include "sim/config.h"
#include "sim/pose2.h"
#include "sim/scenario.h"
#include "sim/world.h"

namespace rockex::rig_sim {

struct RigConfig {
  sim::WorldConfig world;                 // validated by sim::World
  double max_step_m = 0.01;               // per setpoint, > 0
  double max_step_rad = 0.05;             // per setpoint, > 0
  int truth_every_steps = 10;             // >= 1
  double default_rock_x_m = 0.60;         // rock placement when a request's rock_x_m is NaN
  MocapConfig mocap;
  std::size_t max_trajectory_points = 20000;  // per episode, for rendering
};

// ArmSetpoint in, ArmFeedback out: common/rig/arm_link.h (the poses are the
// world's sim::Pose2 field for field, see ToPose2 / ToArmPose).
using rig::ArmFeedback;
using rig::ArmSetpoint;
inline sim::Pose2 ToPose2(const rig::ArmPose& p) { return {p.x_m, p.z_m, p.theta_rad}; }
inline rig::ArmPose ToArmPose(const sim::Pose2& p) { return {p.x_m, p.z_m, p.theta_rad}; }

// GroundTruth.
struct TruthOut {
  int64_t stamp_ns = 0;
  uint32_t episode = 0;
  sim::Pose2 rock;
  double rock_length_m = 0.0;
  sim::Pose2 bucket;
  bool rock_in_bucket = false;
  double rock_clearance_m = 0.0;
  bool at_rest = false;  // from Idle(), not the periodic sample
};

// SoilProfile.
inline constexpr std::size_t kSoilProfilePoints = 128;  // = the IDL's SoilProfile.height_m bound
struct SoilProfileOut {
  int64_t stamp_ns = 0;
  uint32_t episode = 0;
  double x0_m = 0.0;
  double dx_m = 0.0;
  std::vector<double> height_m;  // kSoilProfilePoints
};

// SimResetRequest (NaN placement = default).
struct ResetRequest {
  uint32_t episode = 0;
  sim::SoilCondition soil = sim::SoilCondition::kFlat;
  std::string rock_id = "train_large";
  uint64_t seed = 1;
  double rock_x_m = std::numeric_limits<double>::quiet_NaN();
  double bucket_x_m = std::numeric_limits<double>::quiet_NaN();
  double bucket_z_m = std::numeric_limits<double>::quiet_NaN();
  double bucket_theta_rad = std::numeric_limits<double>::quiet_NaN();
};

// SimResetReply status codes (= the IDL's SIM_RESET_*, checked in main.cc).
inline constexpr int32_t kResetOk = 0;
inline constexpr int32_t kResetBadRequest = 1;   // invalid scenario: nothing changed
inline constexpr int32_t kResetNotSettled = 2;   // built and begun, but did not settle in settle_max_s

struct ResetOutcome {
  int32_t status = kResetOk;
  std::string error;
  sim::ResetResult result;        // valid unless kResetBadRequest
  rig::EpisodeEvent begin;        // BEGIN; publish these (unless kResetBadRequest)
  TruthOut truth;
  SoilProfileOut soil;
  ArmFeedback pose_report;        // seq 0: the bucket's new pose
  std::optional<natnet::Frame> mocap;  // always set unless kResetBadRequest
};

struct StepOutcome {
  ArmFeedback feedback;
  std::optional<TruthOut> truth;
  std::optional<SoilProfileOut> soil;  // at the end of a command (setpoint marked last)
  std::optional<natnet::Frame> mocap;
};

struct RigCounters {
  uint64_t steps = 0;       // setpoints stepped (refused jumps included: they hold still)
  uint64_t faults = 0;      // refused setpoints
  uint64_t resets = 0;
  double step_wall_s = 0.0; // wall time inside World::Step
};

class RigCore {
 public:
  // Throws std::invalid_argument for a bad config (see RigConfig, sim::World,
  // MocapStream). The rig has no scene until the first Reset.
  explicit RigCore(RigConfig config);

  // Builds the scenario. Never throws for a bad request: status
  // kResetBadRequest with the reason (and the previous scene kept).
  // A good reset that replaces a scene advances the rig clock by
  // kResetClockStepNs before it stamps the BEGIN, the pose report and the
  // first frame of the new scene, so every message of the new episode is
  // newer than every one of the old:
  // at one shared stamp, a reader could not tell the previous episode's last
  // frame (the rock in the bucket) from the new scene's first, and the
  // estimator initialised from whichever came last.
  ResetOutcome Reset(const ResetRequest& request);
  static constexpr int64_t kResetClockStepNs = 1'000'000;

  // One ArmSetpoint (protocol above). Throws std::logic_error before the
  // first successful Reset.
  StepOutcome OnSetpoint(const ArmSetpoint& setpoint);

  // Feedback seq 0 with the bucket's current pose. std::logic_error before Reset.
  ArmFeedback PoseReport() const;

  // While the setpoint stream pauses (the service calls this once no
  // setpoint came for idle_flush_ms of wall time, and again every
  // idle_repeat_ms while none comes): a mocap frame at the current rig time
  // in any case (a new frame number, the same pose and noise, which are a
  // function of the stamp), so a NatNet datagram lost on the way to the
  // bridge is replaced. How often this runs changes neither content nor any
  // later output. No feedback and no truth.
  StepOutcome Idle();

  bool has_scene() const { return has_scene_; }
  int64_t clock_ns() const { return clock_ns_; }
  uint32_t episode() const { return episode_; }
  const rig::EpisodeEvent& current_episode() const { return begin_; }
  const sim::World& world() const { return world_; }
  const RigConfig& config() const { return config_; }
  const RigCounters& counters() const { return counters_; }
  const MocapCounters& mocap_counters() const { return mocap_.counters(); }
  // Rock and bucket capture-point paths of the current episode (one point
  // per ground-truth sample), for rendering.
  const std::vector<sim::Point2>& rock_trajectory() const { return rock_path_; }
  const std::vector<sim::Point2>& bucket_trajectory() const { return bucket_path_; }

  // sim::Scenario of a request (defaults applied). Throws std::invalid_argument
  // for an empty rock id.
  sim::Scenario ToScenario(const ResetRequest& request) const;

 private:
  TruthOut Truth();
  SoilProfileOut Soil() const;
  ArmFeedback Refuse(const ArmSetpoint& s, std::string reason);

  RigConfig config_;
  sim::World world_;
  MocapStream mocap_;
  bool has_scene_ = false;
  std::optional<sim::Pose2> pre_reset_pose_;  // the bucket before the last reset, until a setpoint is accepted
  int64_t clock_ns_ = 0;
  uint32_t episode_ = 0;
  rig::EpisodeEvent begin_;
  int steps_since_truth_ = 0;
  RigCounters counters_;
  std::vector<sim::Point2> rock_path_, bucket_path_;
};

}  // namespace rockex::rig_sim
