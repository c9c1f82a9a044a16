// The servo link between the arm driver and an arm (rig_sim, or a real arm's
// backend) as plain types: idl/rig.idl's ArmSetpoint and ArmFeedback, field
// for field with the pose and velocity grouped. One definition, used by
// services/arm_driver and services/rig_sim; the lock-step protocol is in
// services/arm_driver/arm_backend.h. The IDL is the schema (units there).
#pragma once

#include <cstdint>
#include <string>

namespace rockex::rig {

// Bucket capture-point pose in the world x-z plane (ARCHITECTURE.md).
struct ArmPose {
  double x_m = 0.0;
  double z_m = 0.0;
  double theta_rad = 0.0;
};

struct ArmVelocity {
  double vx_mps = 0.0;
  double vz_mps = 0.0;
  double omega_radps = 0.0;
};

// ArmSetpoint. seq 0 with dt_s 0 is a pose query.
struct ArmSetpoint {
  uint64_t seq = 0;
  ArmPose pose;
  // (pose_k - pose_{k-1}) / dt_s: the constant velocity that carries the
  // previous setpoint onto this one over dt_s.
  ArmVelocity velocity;
  double dt_s = 0.0;
  bool last = false;  // the last setpoint of a move or stop
};

// ArmFeedback. seq 0: an unsolicited pose report (start-up, pose query, sim reset).
struct ArmFeedback {
  uint64_t seq = 0;
  int64_t stamp_ns = 0;  // rig clock
  ArmPose pose;
  bool fault = false;
  std::string reason;
};

}  // namespace rockex::rig
