// Names of the rig message enums, as the services log them.
#include "rig/messages.h"

namespace rockex::rig {

const char* ToString(BucketMode mode) {
  switch (mode) {
    case BucketMode::kIdle: return "IDLE";
    case BucketMode::kMoving: return "MOVING";
    case BucketMode::kStopping: return "STOPPING";
    case BucketMode::kHolding: return "HOLDING";
    case BucketMode::kFault: return "FAULT";
  }
  return "?";
}

const char* ToString(CommandKind kind) {
  switch (kind) {
    case CommandKind::kRelative: return "RELATIVE";
    case CommandKind::kAbsolute: return "ABSOLUTE";
    case CommandKind::kStop: return "STOP";
    case CommandKind::kClearFault: return "CLEAR_FAULT";
  }
  return "?";
}

}  // namespace rockex::rig
