// The Universal Robots backend's configuration (a JSON file, checked at
// start) and the frame maths between the driver's bucket-plane pose and the
// controller's TCP pose.
//
// Frames. base: the robot's base frame (what RTDE's actual_TCP_pose and the
// URScript poses use; metres, rotation vectors in rad). world: the rockex
// world frame (ARCHITECTURE.md: x forward, z up, the bucket moves in the
// world x-z plane y = 0). TCP: the bucket's capture point, the tool flange
// moved by tcp_offset (the program's set_tcp, so actual_TCP_pose is the
// capture point's pose).
//
//   T_base_tcp = T_base_world * T_world_tcp(x, z, theta)
//   T_world_tcp(x, z, theta) = ( R_y(-theta) * R0 , (x, 0, z) )
//
// with R_y(-theta) the turn of +x toward +z by theta (the theta convention
// of natnet/calibration.h) and R0 = tool_rotation_at_zero, the TCP's
// orientation in the world at theta = 0. The projection back
// (ToPlane) takes theta = atan2(a_z, a_x), a = R_world_tcp * R0^T * e_x, and
// reports how far the pose is off the plane (|y|, and the tilt angle of
// R_world_tcp * R0^T away from a pure turn about y).
//
// File format (every key required unless marked optional):
// {
//   "host": "192.168.1.10",            "rtde_port": 30004 (opt), "script_port": 30002 (opt),
//   "send_program": true,              // send `program` over script_port at connect (else: runs from the pendant)
//   "program": "rockex_servo.script",  // relative to the config file's folder
//   "output_frequency_hz": 125,        // = the driver's --servo-hz (checked)
//   "register_offset": 24,             // first general purpose register used (24..47: external clients)
//   "watchdog_cycles": 25,             // the program stops after this many cycles without a new counter
//   "lost_connection_s": 0.2,          // no data package this long: fault "lost connection"
//   "reconnect_period_s": 1.0,
//   "world_in_base": {"position_m": [x, y, z], "rotation_vector": [rx, ry, rz]},   // T_base_world
//   "tcp_offset": [x, y, z, rx, ry, rz],           // flange -> capture point
//   "tool_rotation_at_zero": [rx, ry, rz],         // R0, in the world frame
//   "plane_tolerance_m": 0.01, "plane_tolerance_rad": 0.05,
//   "workspace": {"x_m": [min, max], "z_m": [min, max], "theta_rad": [min, max]},  // world, hard limit
//   "max_tcp_speed_mps": 0.25, "max_tcp_accel_mps2": 1.0,  // the driver's --v-max/--a-max must not exceed them
//   "servo": {"lookahead_time_s": 0.1, "gain": 300}   (opt)
// }
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "services/arm_driver/arm_driver_core.h"
#include "services/arm_driver/arm_types.h"

namespace rockex::arm_driver {

struct UrConfig {
  std::string host;
  uint16_t rtde_port = 30004;
  uint16_t script_port = 30002;
  bool send_program = true;
  std::string program_path;  // resolved (absolute or relative to the working directory)
  double output_frequency_hz = 125.0;
  int register_offset = 24;
  int watchdog_cycles = 25;
  double lost_connection_s = 0.2;
  double reconnect_period_s = 1.0;
  Eigen::Isometry3d base_from_world = Eigen::Isometry3d::Identity();
  std::array<double, 6> tcp_offset{};
  Eigen::Matrix3d tool_rotation_at_zero = Eigen::Matrix3d::Identity();
  double plane_tolerance_m = 0.01;
  double plane_tolerance_rad = 0.05;
  Workspace workspace;
  double max_tcp_speed_mps = 0.25;
  double max_tcp_accel_mps2 = 1.0;
  double servo_lookahead_s = 0.1;
  double servo_gain = 300.0;
};

// Parses the JSON text above; `base_dir` resolves a relative program path.
// Throws std::invalid_argument naming the key for a missing, mistyped or
// out-of-range value: ports 1..65535, frequency in (0, 500], register_offset
// 0..42 (six doubles from it), watchdog_cycles >= 2, positive times and
// tolerances, every number finite, a non-empty workspace, a TCP offset
// shorter than 1 m.
UrConfig ParseUrConfig(std::string_view json_text, const std::string& base_dir = ".");
// Reads and parses a file (relative program paths against its folder).
UrConfig LoadUrConfig(const std::string& path);
// The checks between the backend's config and the driver's (throws
// std::invalid_argument): the servo rate is the output frequency, the
// driver's velocity and acceleration limits are within the TCP limits, and
// the driver's workspace box lies inside the backend's.
void CheckAgainstDriver(const UrConfig& ur, const DriverConfig& driver);

// Rotation vector (axis * angle, rad) <-> rotation matrix.
Eigen::Matrix3d FromRotationVector(const Eigen::Vector3d& rv);
Eigen::Vector3d ToRotationVector(const Eigen::Matrix3d& r);

struct PlanarProjection {
  ArmPose pose;                // world x-z plane
  double off_plane_m = 0.0;    // |world y|
  double off_plane_rad = 0.0;  // tilt away from a turn about world y
};

class UrFrames {
 public:
  explicit UrFrames(const UrConfig& config);
  // The base-frame TCP pose (x, y, z, rx, ry, rz) of a planar pose.
  std::array<double, 6> ToBase(const ArmPose& pose) const;
  // The planar pose of a base-frame TCP pose.
  PlanarProjection ToPlane(const std::array<double, 6>& tcp_in_base) const;

 private:
  Eigen::Isometry3d base_from_world_;
  Eigen::Matrix3d r0_;
};

}  // namespace rockex::arm_driver
