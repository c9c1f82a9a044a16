// DDS <-> estimator core conversions.
#include "estimator/dds_convert.h"

#include <cstring>
#include <string>

namespace rockex::estimator {
namespace {
template <std::size_t N>
void Copy(char (&dst)[N], const std::string& s) {
  const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
  std::memcpy(dst, s.data(), n);
  dst[n] = '\0';
}
}  // namespace

RockPoseSample FromDds(const rockex_RockPose& m) {
  return {m.body_id, m.stamp_ns, m.x_m, m.z_m, m.theta_rad, m.tracking_valid};
}

BucketStateSample FromDds(const rockex_BucketState& m) {
  BucketStateSample s;
  s.stamp_ns = m.stamp_ns;
  s.x_m = m.x_m;
  s.z_m = m.z_m;
  s.theta_rad = m.theta_rad;
  s.mode = static_cast<BucketMode>(m.mode);
  s.active_command_id = m.active_command_id;
  s.last_completed_command_id = m.last_completed_command_id;
  s.last_rejected_command_id = m.last_rejected_command_id;
  s.reason = std::string(m.reason, strnlen(m.reason, sizeof m.reason));
  return s;
}

BucketCommandSample FromDds(const rockex_BucketCommand& m) {
  BucketCommandSample c;
  c.command_id = m.command_id;
  c.kind = static_cast<CommandKind>(m.kind);
  c.dx_m = m.dx_m;
  c.dz_m = m.dz_m;
  c.dtheta_rad = m.dtheta_rad;
  c.duration_s = m.duration_s;
  c.issued_ns = m.issued_ns;
  return c;
}

EpisodeEventSample FromDds(const rockex_EpisodeEvent& m) {
  return {m.episode, m.kind == rockex_EPISODE_BEGIN, m.stamp_ns};
}

void ToDds(const Estimate& e, rockex_RockEstimate& out) {
  std::memset(&out, 0, sizeof out);
  out.stamp_ns = e.stamp_ns;
  out.step = e.step;
  out.command_id = e.command_id;
  for (int i = 0; i < 5; ++i) out.mean[i] = e.mean(i);
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) out.covariance[r * 5 + c] = e.covariance(r, c);
  }
  for (int i = 0; i < 3; ++i) out.innovation[i] = e.innovation(i);
  out.nis = e.nis;
  out.updated = e.updated;
  out.stale = e.stale;
  Copy(out.model_server_id, e.model_server_id);
  out.model_version = e.model_version;
  Copy(out.reason, e.reason);
  out.note = static_cast<rockex_EstimateNote>(e.note);
  out.command_seen = e.command_seen;
}

Estimate FromDds(const rockex_RockEstimate& m) {
  Estimate e;
  e.stamp_ns = m.stamp_ns;
  e.step = m.step;
  e.command_id = m.command_id;
  for (int i = 0; i < 5; ++i) e.mean(i) = m.mean[i];
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) e.covariance(r, c) = m.covariance[r * 5 + c];
  }
  for (int i = 0; i < 3; ++i) e.innovation(i) = m.innovation[i];
  e.nis = m.nis;
  e.updated = m.updated;
  e.stale = m.stale;
  e.model_server_id = std::string(m.model_server_id, strnlen(m.model_server_id, sizeof m.model_server_id));
  e.model_version = m.model_version;
  e.reason = std::string(m.reason, strnlen(m.reason, sizeof m.reason));
  e.note = m.note <= rockex_ESTIMATE_UPDATE_FAILED ? static_cast<EstimateNote>(m.note) : EstimateNote::kUpdated;
  e.command_seen = m.command_seen;
  return e;
}

}  // namespace rockex::estimator
