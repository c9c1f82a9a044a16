// A decoded NatNet frame of mocap data (message NAT_FRAMEOFDATA), as the
// parser produces it and the encoder consumes it. Plain data, mocap frame.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace rockex::natnet {

inline constexpr uint16_t kMessageFrameOfData = 7;   // NAT_FRAMEOFDATA
inline constexpr std::size_t kHeaderBytes = 4;       // uint16 message id + uint16 payload bytes
// Largest UDP payload over IPv4 (65535 - 20 IP - 8 UDP). Anything larger is
// not a datagram Motive can have sent.
inline constexpr std::size_t kMaxDatagramBytes = 65507;

// Rigid-body params bit: the body was tracked in this frame.
inline constexpr uint16_t kRigidBodyTrackingValid = 0x01;
// Frame params bits (frame suffix).
inline constexpr uint16_t kFrameRecording = 0x01;
inline constexpr uint16_t kFrameTrackedModelsChanged = 0x02;

// One rigid body as Motive streams it (NatNet >= 3.0: no per-body markers).
// Units are Motive's streaming units, metres by default; mocap frame.
struct RigidBody {
  int32_t id = 0;                                   // streaming id set in Motive
  std::array<float, 3> position_m{0.0f, 0.0f, 0.0f};
  std::array<float, 4> orientation_xyzw{0.0f, 0.0f, 0.0f, 1.0f};  // unit quaternion, body -> mocap
  float mean_error_m = 0.0f;                        // mean marker residual
  uint16_t params = 0;                              // bit kRigidBodyTrackingValid

  bool tracking_valid() const { return (params & kRigidBodyTrackingValid) != 0; }
  friend bool operator==(const RigidBody&, const RigidBody&) = default;
};

// Item counts of the sections the parser walks and validates but does not
// keep (their contents are not needed by rockex). The encoder writes these
// sections empty, so it requires them all zero.
struct OtherSectionCounts {
  int32_t marker_sets = 0;
  int32_t legacy_markers = 0;
  int32_t skeletons = 0;
  int32_t assets = 0;            // NatNet >= 4.1 only
  int32_t labeled_markers = 0;
  int32_t force_plates = 0;
  int32_t devices = 0;

  bool AllZero() const { return *this == OtherSectionCounts{}; }
  friend bool operator==(const OtherSectionCounts&, const OtherSectionCounts&) = default;
};

// NatNet >= 4.1 "precision timestamp" (PTP seconds + fraction). The SDK marks
// it "optionally present"; the parser accepts a 4.1+ suffix with or without it.
struct PrecisionTimestamp {
  uint32_t seconds = 0;
  uint32_t fraction = 0;
  friend bool operator==(const PrecisionTimestamp&, const PrecisionTimestamp&) = default;
};

struct Frame {
  uint32_t frame_number = 0;                 // int32 on the wire; Motive never sends negatives
  std::vector<RigidBody> rigid_bodies;
  OtherSectionCounts other_counts;
  uint32_t timecode = 0;                     // SMPTE hh:mm:ss:ff packed, one byte each
  uint32_t timecode_subframe = 0;
  double timestamp_s = 0.0;                  // Motive frame time, seconds since its start
  uint64_t camera_mid_exposure_ticks = 0;    // host high-resolution clock ticks (NatNet >= 3.0)
  uint64_t camera_data_received_ticks = 0;
  uint64_t transmit_ticks = 0;
  std::optional<PrecisionTimestamp> precision_timestamp;  // NatNet >= 4.1 only
  uint16_t params = 0;                       // kFrameRecording | kFrameTrackedModelsChanged

  // The body with this streaming id, or nullptr. Linear scan (a frame holds
  // a handful of bodies).
  const RigidBody* FindRigidBody(int32_t id) const;

  friend bool operator==(const Frame&, const Frame&) = default;
};

}  // namespace rockex::natnet
