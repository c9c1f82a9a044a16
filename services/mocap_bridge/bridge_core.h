// The mocap bridge's logic without DDS: raw NatNet datagrams in, world-plane
// rock poses out. Picks one rigid body by streaming id, applies the
// mocap-to-world calibration (theta convention in natnet/calibration.h),
// flags lost tracking and counts what it rejected.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "natnet/calibration.h"
#include "natnet/frame.h"
#include "natnet/frame_parser.h"
#include "natnet/version.h"
#include "rig/messages.h"

namespace rockex::mocap_bridge {

struct BridgeConfig {
  natnet::NatNetVersion version;     // the server's NatNet version; must be IsSupported()
  int32_t body_id = 1;               // the rock's streaming id in Motive
  natnet::Calibration calibration;   // mocap -> world
  // A tracked body whose quaternion norm is off 1 by more than this (or with
  // a non-finite value) is treated as lost: 0 < tolerance.
  double quaternion_norm_tolerance = 1e-2;
};

struct BridgeCounters {
  uint64_t datagrams = 0;            // everything offered to ProcessDatagram
  uint64_t packets_ok = 0;           // parsed frames (with or without the body)
  uint64_t truncated = 0;            // kTooShort, kTruncated
  uint64_t oversized = 0;            // kOversized, or cut short by the receiver (wire_bytes > bytes)
  uint64_t other_errors = 0;         // every other parse error
  std::array<uint64_t, natnet::kParseErrorCount> errors_by_reason{};  // indexed by ParseError
  uint64_t frames_without_body = 0;  // parsed, but body_id not in the frame
  uint64_t frames_not_tracked = 0;   // body present, tracking-valid bit clear
  uint64_t frames_invalid_pose = 0;  // tracking-valid, but non-finite / non-unit quaternion
  uint64_t frames_out_of_order = 0;  // frame number not above the previous good frame's
};

class BridgeCore {
 public:
  // Throws std::invalid_argument on an unsupported version or a
  // non-positive quaternion_norm_tolerance.
  explicit BridgeCore(BridgeConfig config);

  // One datagram as received. `wire_bytes` is its size on the wire (the
  // receiver's ReceivedDatagram::wire_bytes); when larger than bytes.size()
  // it was cut short and is counted oversized. Returns the pose (stamp_ns =
  // llround(frame timestamp_s * 1e9): exact for frames < ~23 days) for every
  // parsed frame (tracking_valid false when the body is lost), nullopt when
  // the datagram was rejected (see counters() and last_error()). Never throws.
  std::optional<rig::RockPose> ProcessDatagram(std::span<const uint8_t> bytes, std::size_t wire_bytes);
  std::optional<rig::RockPose> ProcessDatagram(std::span<const uint8_t> bytes) {
    return ProcessDatagram(bytes, bytes.size());
  }

  const BridgeCounters& counters() const { return counters_; }
  // Why the last rejected datagram was rejected (ok() before any rejection).
  const natnet::ParseStatus& last_error() const { return last_error_; }
  const BridgeConfig& config() const { return config_; }

 private:
  BridgeConfig config_;
  BridgeCounters counters_;
  natnet::ParseStatus last_error_;
  natnet::Frame frame_;        // reused: no allocation per datagram in steady state
  rig::RockPose last_good_;
  bool have_frame_ = false;
  uint32_t last_frame_number_ = 0;
};

}  // namespace rockex::mocap_bridge
