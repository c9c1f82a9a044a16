#include "dds/json.h"

#include <string>
#include <vector>

namespace rockex::dds {
namespace {
using nlohmann::json;

template <std::size_t N>
std::string Str(const char (&s)[N]) {
  std::size_t n = 0;
  while (n < N && s[n] != '\0') ++n;
  return std::string(s, n);
}
template <class T, std::size_t N>
json Arr(const T (&a)[N]) {
  return json(std::vector<T>(a, a + N));
}
template <class Seq>
json Seq_(const Seq& s) {
  using V = std::remove_pointer_t<decltype(s._buffer)>;
  if (s._buffer == nullptr) return json::array();
  return json(std::vector<V>(s._buffer, s._buffer + s._length));
}
}  // namespace

#define F(name) j[#name] = s.name
#define S(name) j[#name] = Str(s.name)
#define A(name) j[#name] = Arr(s.name)
#define Q(name) j[#name] = Seq_(s.name)
#define E(name) j[#name] = ToString(s.name)

const char* ToString(rockex_BucketMode v) {
  switch (v) {
    case rockex_BUCKET_IDLE: return "BUCKET_IDLE";
    case rockex_BUCKET_MOVING: return "BUCKET_MOVING";
    case rockex_BUCKET_STOPPING: return "BUCKET_STOPPING";
    case rockex_BUCKET_HOLDING: return "BUCKET_HOLDING";
    case rockex_BUCKET_FAULT: return "BUCKET_FAULT";
  }
  return "?";
}
const char* ToString(rockex_CommandKind v) {
  switch (v) {
    case rockex_COMMAND_RELATIVE: return "COMMAND_RELATIVE";
    case rockex_COMMAND_ABSOLUTE: return "COMMAND_ABSOLUTE";
    case rockex_COMMAND_STOP: return "COMMAND_STOP";
    case rockex_COMMAND_CLEAR_FAULT: return "COMMAND_CLEAR_FAULT";
  }
  return "?";
}
const char* ToString(rockex_EpisodeEventKind v) {
  switch (v) {
    case rockex_EPISODE_BEGIN: return "EPISODE_BEGIN";
    case rockex_EPISODE_END: return "EPISODE_END";
  }
  return "?";
}
const char* ToString(rockex_SoilCondition v) {
  switch (v) {
    case rockex_SOIL_FLAT: return "SOIL_FLAT";
    case rockex_SOIL_DISTURBED: return "SOIL_DISTURBED";
  }
  return "?";
}
const char* ToString(rockex_ControllerStage v) {
  switch (v) {
    case rockex_STAGE_IDLE: return "STAGE_IDLE";
    case rockex_STAGE_APPROACH: return "STAGE_APPROACH";
    case rockex_STAGE_ENGAGE: return "STAGE_ENGAGE";
    case rockex_STAGE_SCOOP: return "STAGE_SCOOP";
    case rockex_STAGE_DONE: return "STAGE_DONE";
    case rockex_STAGE_FAILED: return "STAGE_FAILED";
  }
  return "?";
}

const char* ToString(rockex_DecisionNote v) {
  switch (v) {
    case rockex_DECISION_CONTROLLER: return "DECISION_CONTROLLER";
    case rockex_DECISION_SYNC: return "DECISION_SYNC";
    case rockex_DECISION_STALE_ESTIMATE: return "DECISION_STALE_ESTIMATE";
    case rockex_DECISION_NO_ESTIMATE: return "DECISION_NO_ESTIMATE";
    case rockex_DECISION_BUCKET_SILENT: return "DECISION_BUCKET_SILENT";
    case rockex_DECISION_ARM_FAULT: return "DECISION_ARM_FAULT";
    case rockex_DECISION_EPISODE_END: return "DECISION_EPISODE_END";
  }
  return "?";
}
const char* ToString(rockex_EstimateNote v) {
  switch (v) {
    case rockex_ESTIMATE_UPDATED: return "ESTIMATE_UPDATED";
    case rockex_ESTIMATE_INITIALISED: return "ESTIMATE_INITIALISED";
    case rockex_ESTIMATE_NOT_INITIALISED: return "ESTIMATE_NOT_INITIALISED";
    case rockex_ESTIMATE_BEFORE_BEGIN: return "ESTIMATE_BEFORE_BEGIN";
    case rockex_ESTIMATE_NO_POSE: return "ESTIMATE_NO_POSE";
    case rockex_ESTIMATE_TRACKING_LOST: return "ESTIMATE_TRACKING_LOST";
    case rockex_ESTIMATE_GATED: return "ESTIMATE_GATED";
    case rockex_ESTIMATE_OUTSIDE_DOMAIN: return "ESTIMATE_OUTSIDE_DOMAIN";
    case rockex_ESTIMATE_MOTION_UNKNOWN: return "ESTIMATE_MOTION_UNKNOWN";
    case rockex_ESTIMATE_PREDICT_FAILED: return "ESTIMATE_PREDICT_FAILED";
    case rockex_ESTIMATE_UPDATE_FAILED: return "ESTIMATE_UPDATE_FAILED";
  }
  return "?";
}

const char* ToString(rockex_ModelKind v) {
  switch (v) {
    case rockex_MODEL_EXACT: return "MODEL_EXACT";
    case rockex_MODEL_SPARSE_VARIATIONAL: return "MODEL_SPARSE_VARIATIONAL";
  }
  return "?";
}

json ToJson(const rockex_RockPose& s) {
  json j;
  F(body_id); F(stamp_ns); F(frame_number); F(x_m); F(z_m); F(theta_rad); F(mean_error_m); F(tracking_valid);
  return j;
}
json ToJson(const rockex_BucketState& s) {
  json j;
  F(stamp_ns); F(x_m); F(z_m); F(theta_rad); F(vx_mps); F(vz_mps); F(omega_radps); E(mode);
  F(active_command_id); F(last_completed_command_id); F(last_rejected_command_id); S(reason);
  return j;
}
json ToJson(const rockex_BucketCommand& s) {
  json j;
  F(command_id); E(kind); F(dx_m); F(dz_m); F(dtheta_rad); F(duration_s); F(issued_ns); S(source);
  return j;
}
json ToJson(const rockex_ArmSetpoint& s) {
  json j;
  F(seq); F(x_m); F(z_m); F(theta_rad); F(vx_mps); F(vz_mps); F(omega_radps); F(dt_s); F(last);
  return j;
}
json ToJson(const rockex_ArmFeedback& s) {
  json j;
  F(seq); F(stamp_ns); F(x_m); F(z_m); F(theta_rad); F(fault); S(reason);
  return j;
}
json ToJson(const rockex_GroundTruth& s) {
  json j;
  F(stamp_ns); F(episode); F(rock_x_m); F(rock_z_m); F(rock_theta_rad); F(rock_length_m); F(bucket_x_m);
  F(bucket_z_m); F(bucket_theta_rad); F(rock_in_bucket); F(rock_clearance_m); F(at_rest);
  return j;
}
json ToJson(const rockex_SoilProfile& s) {
  json j;
  F(stamp_ns); F(episode); F(x0_m); F(dx_m); A(height_m);
  return j;
}
json ToJson(const rockex_EpisodeEvent& s) {
  json j;
  F(episode); E(kind); F(stamp_ns); S(scenario); S(rock_id); F(rock_length_m); F(seed); S(outcome);
  return j;
}
json ToJson(const rockex_SimResetRequest& s) {
  json j;
  F(client_id); F(seq); S(target_server); F(episode); E(soil); S(rock_id); F(seed); F(rock_x_m); F(bucket_x_m);
  F(bucket_z_m); F(bucket_theta_rad);
  return j;
}
json ToJson(const rockex_SimResetReply& s) {
  json j;
  F(client_id); F(seq); S(server_id); F(status); S(error); F(rock_x_m); F(rock_z_m); F(rock_theta_rad);
  F(rock_length_m); F(soil_surface_z_m); F(settle_wall_s);
  return j;
}
json ToJson(const rockex_RockEstimate& s) {
  json j;
  F(stamp_ns); F(step); F(command_id); A(mean); A(covariance); A(innovation); F(nis); F(updated); F(stale);
  S(model_server_id); F(model_version); S(reason); E(note); F(command_seen);
  return j;
}
json ToJson(const rockex_ControllerState& s) {
  json j;
  F(stamp_ns); F(episode); E(stage); F(step); F(command_id); F(phi_rad); F(dl_m); F(dtheta_rad);
  A(predicted_mean); A(predicted_variance); F(cost); F(r_r_m); F(round_trips); S(reason); E(note);
  return j;
}
json ToJson(const rockex_ModelStatus& s) {
  json j;
  S(server_id); F(stamp_ns); F(ready); S(model_id); F(model_version); F(training_size); E(model_kind);
  F(inducing_size); F(max_batch);
  F(requests_served); F(load_rps); A(input_min); A(input_max);
  return j;
}
json ToJson(const rockex_PredictRequest& s) {
  json j;
  F(client_id); F(seq); S(target_server); F(n_points); F(want_gradient); Q(inputs);
  return j;
}
json ToJson(const rockex_PredictReply& s) {
  json j;
  F(client_id); F(seq); S(server_id); F(status); S(error); S(model_id); F(model_version); F(n_points); Q(mean);
  Q(variance); Q(mean_gradient); Q(variance_gradient);
  return j;
}
json ToJson(const rockex_ModelReloadRequest& s) {
  json j;
  F(client_id); F(seq); S(target_server); S(model_path);
  return j;
}
json ToJson(const rockex_ModelReloadReply& s) {
  json j;
  F(client_id); F(seq); S(server_id); F(status); S(error); S(model_id); F(model_version); F(training_size);
  return j;
}

#undef F
#undef S
#undef A
#undef Q
#undef E

}  // namespace rockex::dds
