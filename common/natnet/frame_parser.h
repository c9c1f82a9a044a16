// Bounds-checked decoder for NatNet NAT_FRAMEOFDATA datagrams, NatNet 3.0 to
// 5.x. Any datagram (truncated, oversized, garbage) yields either a Frame or
// an error value with a reason; it never reads out of bounds, never allocates
// more than the datagram could describe, and never returns a frame whose
// layout did not account for every payload byte.
//
// Layout decoded (all little endian; "[size]" = int32 byte size of the
// section's items that follows each count in NatNet >= 4.1 only, checked to
// equal the bytes the items actually take):
//   header   uint16 message id (7), uint16 payload bytes (must equal datagram - 4)
//   int32    frame number
//   marker sets     int32 n [size]; n x { NUL-terminated name (<= 256 B), int32 m, m x float[3] }
//   legacy markers  int32 n [size]; n x float[3]
//   rigid bodies    int32 n [size]; n x { int32 id, float[3] pos, float[4] quat xyzw,
//                                         float mean error, int16 params (0x01 tracked) }   (38 B)
//   skeletons       int32 n [size]; n x { int32 id, int32 m, m x rigid body (38 B) }
//   assets (>=4.1)  int32 n  size ; n x { int32 id, int32 r, r x rigid body (38 B),
//                                         int32 m, m x { int32 id, float[3], float size,
//                                                        int16 params, float residual } (26 B) }
//   labeled markers int32 n [size]; n x { int32 id, float[3], float size, int16 params, float residual }
//   force plates    int32 n [size]; n x { int32 id, int32 c, c x { int32 f, f x float } }
//   devices         int32 n [size]; same as force plates
//   suffix   uint32 timecode, uint32 subframe, double timestamp, uint64 x3 (mid-exposure,
//            data received, transmit), [>= 4.1, optional: uint32 x2 precision timestamp],
//            int16 params, int32 end-of-data tag (must be 0: the SDK's "terminating 0")
// A 4.1+ suffix with and without the precision timestamp differ by 8 bytes;
// the payload size tells them apart, and the zero end tag guards the rest.
// Versions 3.0, 3.1 and 4.0 share one layout; 4.1 and everything up to 5.x
// the other (the test is (major, minor) >= (4, 1) as a pair).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "natnet/frame.h"
#include "natnet/version.h"

namespace rockex::natnet {

// Sanity limits on counts, far above any real rig, so that a garbage count is
// an error instead of a huge allocation or a long loop.
struct ParseLimits {
  static constexpr int32_t kMaxMarkerSets = 1000;
  static constexpr int32_t kMaxMarkersPerSet = 10000;
  static constexpr int32_t kMaxLegacyMarkers = 10000;
  static constexpr int32_t kMaxRigidBodies = 1000;
  static constexpr int32_t kMaxSkeletons = 100;
  static constexpr int32_t kMaxBonesPerSkeleton = 1000;
  static constexpr int32_t kMaxAssets = 1000;
  static constexpr int32_t kMaxAssetRigidBodies = 1000;
  static constexpr int32_t kMaxAssetMarkers = 10000;
  static constexpr int32_t kMaxLabeledMarkers = 10000;
  static constexpr int32_t kMaxForcePlates = 64;
  static constexpr int32_t kMaxDevices = 64;
  static constexpr int32_t kMaxChannels = 64;
  static constexpr int32_t kMaxFramesPerChannel = 10000;
  static constexpr std::size_t kMaxNameBytes = 256;  // including the NUL (NatNet MAX_NAMELENGTH)
};

enum class ParseError : uint8_t {
  kOk = 0,
  kUnsupportedVersion,   // version outside 3.0 <= v < 6.0
  kTooShort,             // fewer than 4 bytes: no header
  kOversized,            // datagram larger than kMaxDatagramBytes
  kNotFrameOfData,       // message id != 7 (value = the id)
  kTruncated,            // datagram shorter than the header's payload size (value = header size)
  kTrailingBytes,        // datagram longer than the header's payload size (value = header size)
  kOutOfData,            // a field runs past the end of the payload
  kCountOutOfRange,      // a count is negative or above ParseLimits (value = the count)
  kSectionSizeMismatch,  // NatNet >= 4.1 section byte size disagrees with its items (value = the size)
  kBadString,            // a name has no NUL within ParseLimits::kMaxNameBytes
  kUnusedPayload,        // bytes left over after the end-of-data tag (value = how many)
  kBadEndTag,            // end-of-data tag is not 0 (value = the tag)
};
inline constexpr std::size_t kParseErrorCount = 13;

// Stable snake_case name, e.g. "out_of_data"; used in counters and logs.
const char* ToString(ParseError error);

struct ParseStatus {
  ParseError code = ParseError::kOk;
  const char* field = "";   // static string: the field or section where decoding stopped
  std::size_t offset = 0;   // byte offset in the datagram where that field starts
  int64_t value = 0;        // the offending count / size, where the code says so

  bool ok() const { return code == ParseError::kOk; }
  // "truncated: header payload size 120 but datagram holds 100 (field 'header', byte 0)".
  std::string Describe() const;
};

// Decodes `datagram` (the whole UDP payload, header included) into `frame`,
// reusing its rigid_bodies capacity (no allocation in steady state). On error
// `frame` is left in an unspecified but valid state. Never throws.
ParseStatus ParseFrameOfDataInto(std::span<const uint8_t> datagram, NatNetVersion version, Frame& frame);

// Either a Frame or the reason there is none.
class ParseResult {
 public:
  explicit ParseResult(Frame frame) : frame_(std::move(frame)) {}
  explicit ParseResult(ParseStatus status) : status_(status) {}

  bool ok() const { return frame_.has_value(); }
  explicit operator bool() const { return ok(); }
  // Throws std::logic_error when !ok().
  const Frame& value() const;
  const ParseStatus& status() const { return status_; }
  ParseError error() const { return status_.code; }
  std::string message() const { return status_.Describe(); }

 private:
  std::optional<Frame> frame_;
  ParseStatus status_;
};

// Convenience form of ParseFrameOfDataInto. Never throws.
ParseResult ParseFrameOfData(std::span<const uint8_t> datagram, NatNetVersion version);

}  // namespace rockex::natnet
