// NatNet NAT_FRAMEOFDATA encoder: what Motive streams for a frame holding
// only rigid bodies (the rig simulator stands in for a Motive server). The
// byte layout is the one in frame_parser.h; every other section is written
// with count 0 (and, for NatNet >= 4.1, byte size 0), the end-of-data tag is 0.
#pragma once

#include <cstdint>
#include <vector>

#include "natnet/frame.h"
#include "natnet/version.h"

namespace rockex::natnet {

// Throws std::invalid_argument when the version is unsupported
// (!version.IsSupported()), frame.other_counts is not all zero (their
// contents cannot be encoded), frame.precision_timestamp is set for a version
// below 4.1, or there are more than ParseLimits::kMaxRigidBodies bodies.
std::vector<uint8_t> EncodeFrameOfData(const Frame& frame, NatNetVersion version);

// Same, into `out` (cleared first; its capacity is reused).
void EncodeFrameOfDataInto(const Frame& frame, NatNetVersion version, std::vector<uint8_t>& out);

}  // namespace rockex::natnet
