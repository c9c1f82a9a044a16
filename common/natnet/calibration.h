// The mocap-to-world calibration: a rigid transform from the OptiTrack
// (Motive) frame into the rockex world frame, and the projection of a rigid
// body's pose onto the world x-z plane.
//
//   p_world = R * p_mocap + t        (R: rotation world <- mocap, t in metres)
//   q_world = q_R * q_mocap          (orientations, body -> frame)
//
// World frame (ARCHITECTURE.md): x forward, z up, y = z x x (right handed),
// motion in the x-z plane. Motive is Y-up by default; MotiveYUp() is the
// calibration for a Motive ground plane whose x axis points along world x:
// world x = mocap x, world z = mocap y, world y = -mocap z (R = +90 deg about x).
//
// Theta convention (used by ProjectToPlane / PlanarToMocap and so by the
// whole NatNet path): theta_rad is the angle of the body's x axis in the x-z
// plane, theta = atan2(a_z, a_x) with a = R_world_body * e_x, in (-pi, pi].
// Positive theta turns +x toward +z, i.e. counter-clockwise in a plot with x
// to the right and z up (a right-handed rotation about -y). A planar pose
// (x, z, theta) corresponds to the world orientation
// q = (w = cos(theta/2), x = 0, y = -sin(theta/2), z = 0).
//
// Config file format (ParseCalibration), one `key = value` per line, `#`
// starts a comment, numbers separated by spaces or commas:
//   preset          = motive_y_up | motive_z_up | identity   (optional, default identity;
//                     motive_z_up, Motive's Z-up setting, is the identity: x, y, z map unchanged)
//   rotation_wxyz   = w x y z                   (unit quaternion, |q| within 1e-3 of 1; normalised)
//   rotation_matrix = r00 r01 r02 r10 r11 r12 r20 r21 r22   (row major, orthonormal, det +1, within 1e-6)
//   translation_m   = tx ty tz                  (world position of the mocap origin; default 0 0 0)
// rotation_wxyz and rotation_matrix replace the preset's rotation; giving
// both, an unknown key, a repeated key or a malformed number is an error.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <string_view>

namespace rockex::natnet {

// A pose in the world x-z plane (theta convention above).
struct PlanarPose {
  double x_m = 0.0;
  double z_m = 0.0;
  double theta_rad = 0.0;
};

// A full pose in the mocap frame.
struct MocapPose {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body -> mocap
};

class Calibration {
 public:
  // Identity: mocap frame == world frame.
  Calibration();
  // Throws std::invalid_argument unless |rotation| is within 1e-3 of 1 and
  // everything is finite; the quaternion is normalised.
  Calibration(const Eigen::Quaterniond& rotation_world_from_mocap, const Eigen::Vector3d& translation_m);

  static Calibration Identity() { return Calibration(); }
  static Calibration MotiveYUp();

  const Eigen::Quaterniond& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation_m() const { return translation_m_; }

  Eigen::Vector3d PointToWorld(const Eigen::Vector3d& p_mocap_m) const;
  Eigen::Vector3d PointToMocap(const Eigen::Vector3d& p_world_m) const;

  // World-plane pose of a body at `pose` in the mocap frame. The orientation
  // need not be normalised (it is, first); a zero quaternion gives theta 0.
  PlanarPose ProjectToPlane(const MocapPose& pose) const;
  // Inverse of ProjectToPlane for a body lying in the plane: the mocap pose of
  // a body at planar `pose`, at world y = `y_world_m`. ProjectToPlane of the
  // result gives `pose` back (theta wrapped to (-pi, pi]).
  MocapPose PlanarToMocap(const PlanarPose& pose, double y_world_m = 0.0) const;

 private:
  Eigen::Quaterniond rotation_;
  Eigen::Vector3d translation_m_;
};

// Parses the config format above. Throws std::invalid_argument with the line
// number on any error.
Calibration ParseCalibration(std::string_view text);
// Reads and parses a file. Throws std::invalid_argument when it cannot be read
// or parsed.
Calibration LoadCalibrationFile(const std::string& path);
// Writes `calibration` in the config format (rotation_wxyz + translation_m),
// with 17 significant digits, so ParseCalibration gives it back to ~1e-16.
std::string FormatCalibration(const Calibration& calibration);

}  // namespace rockex::natnet
