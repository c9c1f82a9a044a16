// RigidBody <-> PlanarPose through the calibration.
#include "natnet/rigid_body_pose.h"

namespace rockex::natnet {

MocapPose ToMocapPose(const RigidBody& body) {
  MocapPose pose;
  pose.position_m = Eigen::Vector3d(body.position_m[0], body.position_m[1], body.position_m[2]);
  pose.orientation = Eigen::Quaterniond(body.orientation_xyzw[3], body.orientation_xyzw[0], body.orientation_xyzw[1],
                                        body.orientation_xyzw[2]);
  return pose;
}

PlanarPose ToPlanarPose(const RigidBody& body, const Calibration& calibration) {
  return calibration.ProjectToPlane(ToMocapPose(body));
}

RigidBody ToRigidBody(int32_t id, const PlanarPose& pose, const Calibration& calibration, bool tracked,
                      float mean_error_m, double y_world_m) {
  const MocapPose mocap = calibration.PlanarToMocap(pose, y_world_m);
  RigidBody body;
  body.id = id;
  for (int i = 0; i < 3; ++i) body.position_m[i] = static_cast<float>(mocap.position_m[i]);
  body.orientation_xyzw = {static_cast<float>(mocap.orientation.x()), static_cast<float>(mocap.orientation.y()),
                           static_cast<float>(mocap.orientation.z()), static_cast<float>(mocap.orientation.w())};
  body.mean_error_m = mean_error_m;
  body.params = tracked ? kRigidBodyTrackingValid : 0;
  return body;
}

}  // namespace rockex::natnet
