// Frame helpers.
#include "natnet/frame.h"

namespace rockex::natnet {

const RigidBody* Frame::FindRigidBody(int32_t id) const {
  for (const RigidBody& body : rigid_bodies) {
    if (body.id == id) return &body;
  }
  return nullptr;
}

}  // namespace rockex::natnet
