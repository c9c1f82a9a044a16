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

rig::BucketState FromDds(const rockex_BucketState& in) {
  rig::BucketState out;
  out.stamp_ns = in.stamp_ns;
  out.x_m = in.x_m;
  out.z_m = in.z_m;
  out.theta_rad = in.theta_rad;
  out.vx_mps = in.vx_mps;
  out.vz_mps = in.vz_mps;
  out.omega_radps = in.omega_radps;
  out.mode = static_cast<rig::BucketMode>(in.mode);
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

rig::BucketCommand FromDds(const rockex_BucketCommand& in) {
  rig::BucketCommand out;
  out.command_id = in.command_id;
  out.kind = static_cast<rig::CommandKind>(in.kind);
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
  out.kind = in.kind == rig::EpisodeEventKind::kBegin ? rockex_EPISODE_BEGIN : rockex_EPISODE_END;
  out.stamp_ns = in.stamp_ns;
  CopyString(out.scenario, in.scenario);
  CopyString(out.rock_id, in.rock_id);
  out.rock_length_m = in.rock_length_m;
  out.seed = in.seed;
  CopyString(out.outcome, in.outcome);
}

rig::EpisodeEvent FromDds(const rockex_EpisodeEvent& in) {
  rig::EpisodeEvent out;
  out.episode = in.episode;
  out.kind = in.kind == rockex_EPISODE_BEGIN ? rig::EpisodeEventKind::kBegin : rig::EpisodeEventKind::kEnd;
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

rig::RockEstimate FromDds(const rockex_RockEstimate& in) {
  rig::RockEstimate out;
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
  out.note = in.note <= rockex_ESTIMATE_UPDATE_FAILED ? static_cast<rig::EstimateNote>(in.note)
                                                      : rig::EstimateNote::kUpdated;
  out.command_seen = in.command_seen;
  return out;
}

}  // namespace rockex::dds
