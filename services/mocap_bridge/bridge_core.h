// The mocap bridge's logic without DDS: raw NatNet datagrams in, world-plane
// rock poses out. Picks one rigid body by streaming id or by its Motive name
// (resolved from the command channel's model definitions), applies the
// mocap-to-world calibration (theta convention in natnet/calibration.h),
// stamps the pose on the rig clock, flags lost tracking, counts what it
// rejected and says why nothing arrives (Diagnose).
//
// Command channel events (from the service's NatNet client, any order):
// OnServerInfo adopts the server's NatNet version (detected, not assumed) and
// its camera clock frequency; OnModelDefinitions resolves body_name to its
// streaming id (until then, with a name configured, frames are parsed and
// counted but give no pose).
//
// Stamps (TimestampSource):
//  - kFrame: llround(frame timestamp_s * 1e9): the frame's own clock is the
//    rig clock (rig_sim's simulated Motive).
//  - kCameraExposure: a real Motive. The pose's time is the cameras'
//    mid-exposure; the transmit time and the receive time put Motive's
//    high-resolution clock on the rig clock (rig/source_clock.h):
//    stamp = mid_exposure + offset, offset = min(received - transmit). Needs
//    the clock frequency (server info); without it the frame timestamp
//    stands for both instants.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "natnet/calibration.h"
#include "natnet/command.h"
#include "natnet/frame.h"
#include "natnet/frame_parser.h"
#include "natnet/version.h"
#include "rig/messages.h"
#include "rig/source_clock.h"

namespace rockex::mocap_bridge {

enum class TimestampSource { kFrame, kCameraExposure };

struct BridgeConfig {
  natnet::NatNetVersion version;     // the server's NatNet version; must be IsSupported() (server info replaces it)
  int32_t body_id = 1;               // the rock's streaming id in Motive (unused when body_name is set)
  std::string body_name;             // the rock's rigid body name in Motive; empty: use body_id
  TimestampSource timestamps = TimestampSource::kFrame;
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
  uint64_t frames_body_unresolved = 0;  // parsed while body_name has no id yet (no model definitions)
  uint64_t poses = 0;                // tracking-valid poses returned
};

// Why no pose came in a window (Diagnose), most basic cause first.
enum class Silence {
  kNone,              // poses arrived
  kNoPackets,         // no datagram at all: multicast group / interface, firewall, streaming off
  kOtherVersion,      // datagrams, none parses as the configured/detected NatNet version
  kBodyNotDefined,    // body_name is not in Motive's model definitions (or none received yet)
  kBodyNotInFrames,   // frames parse but do not carry the body's id
  kBodyNotTracked,    // the body is in the frames, its tracking-valid bit clear (or its pose invalid)
};
const char* ToString(Silence s);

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
  // `received_rig_ns`: when it arrived, on the rig clock (kCameraExposure only).
  std::optional<rig::RockPose> ProcessDatagram(std::span<const uint8_t> bytes, std::size_t wire_bytes,
                                               int64_t received_rig_ns = 0);
  std::optional<rig::RockPose> ProcessDatagram(std::span<const uint8_t> bytes) {
    return ProcessDatagram(bytes, bytes.size());
  }

  // Command channel replies (see the top). OnServerInfo returns false (and
  // keeps the previous version) when the server's NatNet version is not
  // supported. OnModelDefinitions returns whether body_name was found (true
  // when no name is configured).
  bool OnServerInfo(const natnet::ServerInfo& info);
  bool OnModelDefinitions(const natnet::ModelDefinitions& defs);
  const std::optional<natnet::ServerInfo>& server_info() const { return server_info_; }
  // The body's streaming id, once known.
  std::optional<int32_t> body_id() const { return body_id_; }
  const natnet::NatNetVersion& version() const { return config_.version; }

  // Why no pose arrived since `before` (an earlier counters() copy), and a
  // one-line explanation for the operator.
  Silence Diagnose(const BridgeCounters& before) const;
  std::string Explain(Silence s) const;

  const BridgeCounters& counters() const { return counters_; }
  // Why the last rejected datagram was rejected (ok() before any rejection).
  const natnet::ParseStatus& last_error() const { return last_error_; }
  const BridgeConfig& config() const { return config_; }

 private:
  BridgeConfig config_;
  std::optional<int32_t> body_id_;
  std::optional<natnet::ServerInfo> server_info_;
  std::optional<natnet::ModelDefinitions> models_;
  rig::SourceClock clock_;
  BridgeCounters counters_;
  natnet::ParseStatus last_error_;
  natnet::Frame frame_;        // reused: no allocation per datagram in steady state
  rig::RockPose last_good_;
  bool have_frame_ = false;
  uint32_t last_frame_number_ = 0;
};

}  // namespace rockex::mocap_bridge
