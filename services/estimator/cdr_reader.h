// Decodes recorded CDR bytes (one DDS sample as stored in an MCAP message,
// with its 4-byte encapsulation header) of the @final rig types the
// estimator needs into the idlc C structs. Supports XCDR1 (PLAIN_CDR, ids
// 0x0000/0x0001, 8-byte alignment of 8-byte members) and XCDR2 (PLAIN_CDR2,
// ids 0x0006/0x0007, alignment capped at 4), either byte order; alignment is
// relative to the end of the header. Our own reader, not Cyclone's serdata:
// the recordings must be decodable without a participant or a topic.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>

#include "rig.h"

namespace rockex::estimator {

class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Each throws CdrError on an unknown encapsulation, truncated bytes or a
// string longer than its bound.
void DecodeCdr(std::span<const uint8_t> bytes, rockex_RockPose& out);
void DecodeCdr(std::span<const uint8_t> bytes, rockex_BucketState& out);
void DecodeCdr(std::span<const uint8_t> bytes, rockex_BucketCommand& out);
void DecodeCdr(std::span<const uint8_t> bytes, rockex_EpisodeEvent& out);

}  // namespace rockex::estimator
