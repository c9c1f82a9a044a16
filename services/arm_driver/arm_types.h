// Plain data the arm driver core exchanges with its service and its backends:
// limits, commands and the published state. They carry idl/rig.idl's
// BucketCommand and BucketState without DDS (pose and velocity grouped for the
// trajectory; the enums are common/rig's), so the logic is tested without a
// network. The servo link (ArmPose, ArmSetpoint, ArmFeedback) is
// common/rig/arm_link.h, shared with rig_sim.
#pragma once

#include <cstdint>
#include <string>

#include "rig/arm_link.h"
#include "rig/messages.h"

namespace rockex::arm_driver {

using rig::ArmPose;
using rig::ArmVelocity;
using rig::ArmSetpoint;
using rig::ArmFeedback;

// Per-axis limits (x and z share the linear ones). All > 0.
struct ArmLimits {
  double v_max_mps = 0.25;          // |vx|, |vz|
  double omega_max_radps = 0.5;     // |omega|
  double a_max_mps2 = 1.0;          // |ax|, |az|
  double alpha_max_radps2 = 2.0;    // |d omega / dt|
};

// Workspace box for command targets: min < max on every axis.
struct Workspace {
  double x_min_m = -1.0, x_max_m = 3.0;
  double z_min_m = -1.0, z_max_m = 2.0;
  double theta_min_rad = -3.14159265358979323846, theta_max_rad = 3.14159265358979323846;
  bool Contains(const ArmPose& p) const {
    return p.x_m >= x_min_m && p.x_m <= x_max_m && p.z_m >= z_min_m && p.z_m <= z_max_m &&
           p.theta_rad >= theta_min_rad && p.theta_rad <= theta_max_rad;
  }
};

// BucketCommand. RELATIVE: (a, b, c) = (dx_m, dz_m, dtheta_rad); ABSOLUTE:
// the target (x_m, z_m, theta_rad).
struct Command {
  uint64_t command_id = 0;     // > 0, strictly increasing per writer
  uint64_t writer = 0;         // who sent it (DDS publication handle); ids are checked per writer
  rig::CommandKind kind = rig::CommandKind::kRelative;
  double dx_m = 0.0;
  double dz_m = 0.0;
  double dtheta_rad = 0.0;
  double duration_s = 0.0;
  int64_t issued_ns = 0;       // rig clock
  std::string source;
};

// BucketState.
struct DriverState {
  int64_t stamp_ns = 0;        // rig clock of the feedback the pose comes from
  ArmPose pose;                // measured (last feedback)
  ArmVelocity velocity;        // of the last acknowledged setpoint; zero at rest
  rig::BucketMode mode = rig::BucketMode::kIdle;
  uint64_t active_command_id = 0;
  uint64_t last_completed_command_id = 0;
  uint64_t last_rejected_command_id = 0;
  std::string reason;          // why the last command was rejected or why we stopped
};

}  // namespace rockex::arm_driver
