// Between a streamed NatNet rigid body (mocap frame, float) and a world-plane
// pose, through the calibration. The rig simulator uses ToRigidBody to stream
// what Motive would; the mocap bridge uses ToPlanarPose on what it receives.
#pragma once

#include <cstdint>

#include "natnet/calibration.h"
#include "natnet/frame.h"

namespace rockex::natnet {

// The body's mocap pose (floats widened to double).
MocapPose ToMocapPose(const RigidBody& body);

// calibration.ProjectToPlane(ToMocapPose(body)). Float transport limits the
// round trip ToPlanarPose(ToRigidBody(p)) to ~1e-7 relative (about 1e-7 m and
// 1e-6 rad for poses within a few metres of the mocap origin).
PlanarPose ToPlanarPose(const RigidBody& body, const Calibration& calibration);

// The body Motive would stream for a rock at planar `pose` (world y =
// y_world_m), params = kRigidBodyTrackingValid when `tracked`.
RigidBody ToRigidBody(int32_t id, const PlanarPose& pose, const Calibration& calibration, bool tracked = true,
                      float mean_error_m = 0.0f, double y_world_m = 0.0);

}  // namespace rockex::natnet
