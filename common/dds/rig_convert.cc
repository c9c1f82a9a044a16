// DDS samples <-> common/rig messages, field for field.
#include "dds/rig_convert.h"

#include <cstring>
#include <string>

#include "dds/sample.h"

namespace rockex::dds {
namespace {
template <std::size_t N>
std::string Str(const char (&s)[N]) {
  return std::string(s, strnlen(s, N));
}

// The wire value `v` of an enum whose IDL enumerators are 0..last as the
// plain enum; false with `error` ("BucketState.mode 7 is not a BucketMode
// (0..4)") when it names none.
template <class E, class W>
bool EnumFromWire(W v, W last, const char* field, const char* type, E& out, std::string& error) {
  const auto i = static_cast<long long>(v);
  if (i < 0 || i > static_cast<long long>(last)) {
    error = std::string(field) + " " + std::to_string(i) + " is not a " + type + " (0.." +
            std::to_string(static_cast<long long>(last)) + ")";
    return false;
  }
  out = static_cast<E>(i);
  return true;
}

// The throwing form of a checked FromDds.
template <class Plain, class Wire>
Plain OrThrow(const Wire& in) {
  std::string error;
  auto out = FromDds(in, error);
  if (!out) throw BadSample(error);
  return std::move(*out);
}
}  // namespace

void ToDds(const rig::RockPose& in, rockex_RockPose& out) {
  out.body_id = in.body_id;
  out.stamp_ns = in.stamp_ns;
  out.frame_number = in.frame_number;
  out.x_m = in.x_m;
  out.z_m = in.z_m;
  out.theta_rad = in.theta_rad;
  out.mean_error_m = in.mean_error_m;
  out.tracking_valid = in.tracking_valid;
}

rig::RockPose FromDds(const rockex_RockPose& in) {
  rig::RockPose out;
  out.body_id = in.body_id;
  out.stamp_ns = in.stamp_ns;
  out.frame_number = in.frame_number;
  out.x_m = in.x_m;
  out.z_m = in.z_m;
  out.theta_rad = in.theta_rad;
  out.mean_error_m = in.mean_error_m;
  out.tracking_valid = in.tracking_valid;
  return out;
}

rockex_BucketMode ToDds(rig::BucketMode v) { return static_cast<rockex_BucketMode>(v); }
rockex_CommandKind ToDds(rig::CommandKind v) { return static_cast<rockex_CommandKind>(v); }

void ToDds(const rig::BucketState& in, rockex_BucketState& out) {
  out.stamp_ns = in.stamp_ns;
  out.x_m = in.x_m;
  out.z_m = in.z_m;
  out.theta_rad = in.theta_rad;
  out.vx_mps = in.vx_mps;
  out.vz_mps = in.vz_mps;
  out.omega_radps = in.omega_radps;
  out.mode = ToDds(in.mode);
  out.active_command_id = in.active_command_id;
  out.last_completed_command_id = in.last_completed_command_id;
  out.last_rejected_command_id = in.last_rejected_command_id;
  CopyString(out.reason, in.reason);
}

rig::BucketState FromDds(const rockex_BucketState& in) { return OrThrow<rig::BucketState>(in); }

std::optional<rig::BucketState> FromDds(const rockex_BucketState& in, std::string& error) {
  rig::BucketState out;
  if (!EnumFromWire(in.mode, rockex_BUCKET_FAULT, "BucketState.mode", "BucketMode", out.mode, error)) {
    return std::nullopt;
  }
  out.stamp_ns = in.stamp_ns;
  out.x_m = in.x_m;
  out.z_m = in.z_m;
  out.theta_rad = in.theta_rad;
  out.vx_mps = in.vx_mps;
  out.vz_mps = in.vz_mps;
  out.omega_radps = in.omega_radps;
  out.active_command_id = in.active_command_id;
  out.last_completed_command_id = in.last_completed_command_id;
  out.last_rejected_command_id = in.last_rejected_command_id;
  out.reason = Str(in.reason);
  return out;
}

void ToDds(const rig::BucketCommand& in, rockex_BucketCommand& out) {
  out.command_id = in.command_id;
  out.kind = ToDds(in.kind);
  out.dx_m = in.dx_m;
  out.dz_m = in.dz_m;
  out.dtheta_rad = in.dtheta_rad;
  out.duration_s = in.duration_s;
  out.issued_ns = in.issued_ns;
  CopyString(out.source, in.source);
}

rig::BucketCommand FromDds(const rockex_BucketCommand& in) { return OrThrow<rig::BucketCommand>(in); }

std::optional<rig::BucketCommand> FromDds(const rockex_BucketCommand& in, std::string& error) {
  rig::BucketCommand out;
  if (!EnumFromWire(in.kind, rockex_COMMAND_CLEAR_FAULT, "BucketCommand.kind", "CommandKind", out.kind, error)) {
    return std::nullopt;
  }
  out.command_id = in.command_id;
  out.dx_m = in.dx_m;
  out.dz_m = in.dz_m;
  out.dtheta_rad = in.dtheta_rad;
  out.duration_s = in.duration_s;
  out.issued_ns = in.issued_ns;
  out.source = Str(in.source);
  return out;
}

void ToDds(const rig::EpisodeEvent& in, rockex_EpisodeEvent& out) {
  out.episode = in.episode;
  out.kind = static_cast<rockex_EpisodeEventKind>(in.kind);
  out.stamp_ns = in.stamp_ns;
  CopyString(out.scenario, in.scenario);
  CopyString(out.rock_id, in.rock_id);
  out.rock_length_m = in.rock_length_m;
  out.seed = in.seed;
  CopyString(out.outcome, in.outcome);
}

rig::EpisodeEvent FromDds(const rockex_EpisodeEvent& in) { return OrThrow<rig::EpisodeEvent>(in); }

std::optional<rig::EpisodeEvent> FromDds(const rockex_EpisodeEvent& in, std::string& error) {
  rig::EpisodeEvent out;
  if (!EnumFromWire(in.kind, rockex_EPISODE_END, "EpisodeEvent.kind", "EpisodeEventKind", out.kind, error)) {
    return std::nullopt;
  }
  out.episode = in.episode;
  out.stamp_ns = in.stamp_ns;
  out.scenario = Str(in.scenario);
  out.rock_id = Str(in.rock_id);
  out.rock_length_m = in.rock_length_m;
  out.seed = in.seed;
  out.outcome = Str(in.outcome);
  return out;
}

void ToDds(const rig::RockEstimate& in, rockex_RockEstimate& out) {
  out.stamp_ns = in.stamp_ns;
  out.step = in.step;
  out.command_id = in.command_id;
  for (int i = 0; i < 5; ++i) out.mean[i] = in.mean(i);
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) out.covariance[r * 5 + c] = in.covariance(r, c);
  }
  for (int i = 0; i < 3; ++i) out.innovation[i] = in.innovation(i);
  out.nis = in.nis;
  out.updated = in.updated;
  out.stale = in.stale;
  CopyString(out.model_server_id, in.model_server_id);
  out.model_version = in.model_version;
  CopyString(out.reason, in.reason);
  out.note = static_cast<rockex_EstimateNote>(in.note);
  out.command_seen = in.command_seen;
}

rig::RockEstimate FromDds(const rockex_RockEstimate& in) { return OrThrow<rig::RockEstimate>(in); }

std::optional<rig::RockEstimate> FromDds(const rockex_RockEstimate& in, std::string& error) {
  rig::RockEstimate out;
  if (!EnumFromWire(in.note, rockex_ESTIMATE_UPDATE_FAILED, "RockEstimate.note", "EstimateNote", out.note, error)) {
    return std::nullopt;
  }
  out.stamp_ns = in.stamp_ns;
  out.step = in.step;
  out.command_id = in.command_id;
  for (int i = 0; i < 5; ++i) out.mean(i) = in.mean[i];
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) out.covariance(r, c) = in.covariance[r * 5 + c];
  }
  for (int i = 0; i < 3; ++i) out.innovation(i) = in.innovation[i];
  out.nis = in.nis;
  out.updated = in.updated;
  out.stale = in.stale;
  out.model_server_id = Str(in.model_server_id);
  out.model_version = in.model_version;
  out.reason = Str(in.reason);
  out.command_seen = in.command_seen;
  return out;
}

void ToDds(const rig::ControllerState& in, rockex_ControllerState& out) {
  out.stamp_ns = in.stamp_ns;
  out.episode = in.episode;
  out.stage = static_cast<rockex_ControllerStage>(in.stage);
  out.step = in.step;
  out.command_id = in.command_id;
  out.phi_rad = in.phi_rad;
  out.dl_m = in.dl_m;
  out.dtheta_rad = in.dtheta_rad;
  for (int i = 0; i < 3; ++i) {
    out.predicted_mean[i] = in.predicted_mean(i);
    out.predicted_variance[i] = in.predicted_variance(i);
  }
  out.cost = in.cost;
  out.r_r_m = in.r_r_m;
  out.round_trips = in.round_trips;
  CopyString(out.reason, in.reason);
  out.note = static_cast<rockex_DecisionNote>(in.note);
}

rig::ControllerState FromDds(const rockex_ControllerState& in) { return OrThrow<rig::ControllerState>(in); }

std::optional<rig::ControllerState> FromDds(const rockex_ControllerState& in, std::string& error) {
  rig::ControllerState out;
  if (!EnumFromWire(in.stage, rockex_STAGE_FAILED, "ControllerState.stage", "ControllerStage", out.stage, error) ||
      !EnumFromWire(in.note, rockex_DECISION_EPISODE_END, "ControllerState.note", "DecisionNote", out.note, error)) {
    return std::nullopt;
  }
  out.stamp_ns = in.stamp_ns;
  out.episode = in.episode;
  out.step = in.step;
  out.command_id = in.command_id;
  out.phi_rad = in.phi_rad;
  out.dl_m = in.dl_m;
  out.dtheta_rad = in.dtheta_rad;
  for (int i = 0; i < 3; ++i) {
    out.predicted_mean(i) = in.predicted_mean[i];
    out.predicted_variance(i) = in.predicted_variance[i];
  }
  out.cost = in.cost;
  out.r_r_m = in.r_r_m;
  out.round_trips = in.round_trips;
  out.reason = Str(in.reason);
  return out;
}

}  // namespace rockex::dds
