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
  last_good_.body_id = config_.body_id;
  last_good_.x_m = last_good_.z_m = last_good_.theta_rad = last_good_.mean_error_m = kNaN;
}

std::optional<rig::RockPose> BridgeCore::ProcessDatagram(std::span<const uint8_t> bytes, std::size_t wire_bytes) {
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

  rig::RockPose sample = last_good_;
  sample.body_id = config_.body_id;
  sample.frame_number = frame_.frame_number;
  sample.stamp_ns = std::isfinite(frame_.timestamp_s) && std::abs(frame_.timestamp_s) < 9.2e9
                        ? std::llround(frame_.timestamp_s * 1e9)
                        : 0;
  sample.tracking_valid = false;

  const natnet::RigidBody* body = frame_.FindRigidBody(config_.body_id);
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
  return sample;
}

}  // namespace rockex::mocap_bridge
