// Mocap bridge core: datagram -> rig::RockPose.
#include "services/mocap_bridge/bridge_core.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "natnet/rigid_body_pose.h"

namespace rockex::mocap_bridge {
namespace {

bool IsValidPose(const natnet::RigidBody& body, double norm_tolerance) {
  double norm2 = 0.0;
  for (float q : body.orientation_xyzw) {
    if (!std::isfinite(q)) return false;
    norm2 += static_cast<double>(q) * q;
  }
  for (float p : body.position_m) {
    if (!std::isfinite(p)) return false;
  }
  return std::abs(std::sqrt(norm2) - 1.0) <= norm_tolerance;
}

}  // namespace

BridgeCore::BridgeCore(BridgeConfig config) : config_(std::move(config)) {
  if (!config_.version.IsSupported()) {
    throw std::invalid_argument("BridgeCore: unsupported NatNet version " + natnet::ToString(config_.version));
  }
  if (!(config_.quaternion_norm_tolerance > 0.0)) {
    throw std::invalid_argument("BridgeCore: quaternion_norm_tolerance must be > 0");
  }
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  if (config_.body_name.empty()) body_id_ = config_.body_id;
  last_good_.body_id = body_id_.value_or(0);
  last_good_.x_m = last_good_.z_m = last_good_.theta_rad = last_good_.mean_error_m = kNaN;
}

const char* ToString(Silence s) {
  switch (s) {
    case Silence::kNone: return "none";
    case Silence::kNoPackets: return "no_packets";
    case Silence::kOtherVersion: return "other_version";
    case Silence::kBodyNotDefined: return "body_not_defined";
    case Silence::kBodyNotInFrames: return "body_not_in_frames";
    case Silence::kBodyNotTracked: return "body_not_tracked";
  }
  return "?";
}

bool BridgeCore::OnServerInfo(const natnet::ServerInfo& info) {
  server_info_ = info;
  if (!info.natnet.IsSupported()) return false;
  config_.version = info.natnet;
  return true;
}

bool BridgeCore::OnModelDefinitions(const natnet::ModelDefinitions& defs) {
  models_ = defs;
  if (config_.body_name.empty()) return true;
  const natnet::RigidBodyDefinition* b = defs.Find(config_.body_name);
  if (b == nullptr) return false;  // keep an id found earlier: Motive may be mid-edit
  body_id_ = b->id;
  last_good_.body_id = b->id;
  return true;
}

Silence BridgeCore::Diagnose(const BridgeCounters& before) const {
  const BridgeCounters& c = counters_;
  if (c.poses > before.poses) return Silence::kNone;
  if (c.datagrams == before.datagrams) return Silence::kNoPackets;
  if (c.packets_ok == before.packets_ok) return Silence::kOtherVersion;
  if (c.frames_body_unresolved > before.frames_body_unresolved) return Silence::kBodyNotDefined;
  if (c.frames_not_tracked > before.frames_not_tracked || c.frames_invalid_pose > before.frames_invalid_pose) {
    return Silence::kBodyNotTracked;
  }
  return Silence::kBodyNotInFrames;
}

std::string BridgeCore::Explain(Silence s) const {
  const std::string body = config_.body_name.empty() ? "body id " + std::to_string(config_.body_id)
                                                     : "rigid body '" + config_.body_name + "'";
  switch (s) {
    case Silence::kNone: return "poses arrive";
    case Silence::kNoPackets:
      return "no NatNet packets at all: check Motive's streaming is on, its transmission type (multicast/unicast) "
             "and interface match ours, and that UDP 1510/1511 pass the firewall";
    case Silence::kOtherVersion: {
      std::string e = "packets arrive but none parses as NatNet " + natnet::ToString(config_.version);
      if (server_info_ && !server_info_->natnet.IsSupported()) {
        e += " (the server streams NatNet " + natnet::ToString(server_info_->natnet) + ", not supported)";
      } else if (!server_info_) {
        e += " (no server info: another NatNet version? set --natnet-version or enable the command channel)";
      }
      return e + "; last error: " + last_error_.Describe();
    }
    case Silence::kBodyNotDefined: {
      if (!models_) return body + ": no model definitions from the server yet (command channel, port 1510)";
      std::string names;
      for (const auto& b : models_->rigid_bodies) names += (names.empty() ? "" : ", ") + b.name;
      return body + " is not in Motive's model definitions (rigid bodies: " + (names.empty() ? "none" : names) + ")";
    }
    case Silence::kBodyNotInFrames:
      return body + " (id " + std::to_string(body_id_.value_or(-1)) +
             ") is not in the frames: is the asset enabled for streaming in Motive?";
    case Silence::kBodyNotTracked:
      return body + " is in the frames but not tracked: markers occluded or out of the cameras' view";
  }
  return "?";
}

std::optional<rig::RockPose> BridgeCore::ProcessDatagram(std::span<const uint8_t> bytes, std::size_t wire_bytes,
                                                         int64_t received_rig_ns) {
  ++counters_.datagrams;
  if (wire_bytes > bytes.size()) {
    last_error_ = natnet::ParseStatus{natnet::ParseError::kOversized, "datagram", 0,
                                      static_cast<int64_t>(wire_bytes)};
    ++counters_.oversized;
    ++counters_.errors_by_reason[static_cast<std::size_t>(natnet::ParseError::kOversized)];
    return std::nullopt;
  }
  const natnet::ParseStatus status = natnet::ParseFrameOfDataInto(bytes, config_.version, frame_);
  if (!status.ok()) {
    last_error_ = status;
    ++counters_.errors_by_reason[static_cast<std::size_t>(status.code)];
    switch (status.code) {
      case natnet::ParseError::kTooShort:
      case natnet::ParseError::kTruncated: ++counters_.truncated; break;
      case natnet::ParseError::kOversized: ++counters_.oversized; break;
      default: ++counters_.other_errors; break;
    }
    return std::nullopt;
  }
  ++counters_.packets_ok;
  if (have_frame_ && frame_.frame_number <= last_frame_number_) ++counters_.frames_out_of_order;
  have_frame_ = true;
  last_frame_number_ = frame_.frame_number;

  if (!body_id_) {
    ++counters_.frames_body_unresolved;
    return std::nullopt;
  }
  rig::RockPose sample = last_good_;
  sample.body_id = *body_id_;
  sample.frame_number = frame_.frame_number;
  const int64_t frame_ns = std::isfinite(frame_.timestamp_s) && std::abs(frame_.timestamp_s) < 9.2e9
                               ? std::llround(frame_.timestamp_s * 1e9)
                               : 0;
  if (config_.timestamps == TimestampSource::kFrame) {
    sample.stamp_ns = frame_ns;
  } else {
    const uint64_t hz = server_info_ ? server_info_->clock_frequency_hz : 0;
    // A clock rate or tick count from the network that would overflow the
    // nanosecond arithmetic (a garbage server info) falls back to the frame's
    // own stamp: hz at most 1e10, ticks below 9e9 s.
    const bool plausible = hz > 0 && hz <= 10'000'000'000ull && frame_.transmit_ticks / hz < 9'000'000'000ull;
    if (plausible && frame_.transmit_ticks >= frame_.camera_mid_exposure_ticks) {
      auto ns = [hz](uint64_t ticks) {
        return static_cast<int64_t>(ticks / hz) * 1'000'000'000 +
               static_cast<int64_t>((ticks % hz) * 1'000'000'000ull / hz);
      };
      sample.stamp_ns = clock_.ToRig(ns(frame_.camera_mid_exposure_ticks), ns(frame_.transmit_ticks), received_rig_ns);
    } else {
      sample.stamp_ns = clock_.ToRig(frame_ns, received_rig_ns);
    }
  }
  sample.tracking_valid = false;

  const natnet::RigidBody* body = frame_.FindRigidBody(*body_id_);
  if (body == nullptr) {
    ++counters_.frames_without_body;
    return sample;
  }
  if (!body->tracking_valid()) {
    ++counters_.frames_not_tracked;
    return sample;
  }
  if (!IsValidPose(*body, config_.quaternion_norm_tolerance)) {
    ++counters_.frames_invalid_pose;
    return sample;
  }
  const natnet::PlanarPose pose = natnet::ToPlanarPose(*body, config_.calibration);
  sample.x_m = pose.x_m;
  sample.z_m = pose.z_m;
  sample.theta_rad = pose.theta_rad;
  sample.mean_error_m = body->mean_error_m;
  sample.tracking_valid = true;
  last_good_ = sample;
  ++counters_.poses;
  return sample;
}

}  // namespace rockex::mocap_bridge
