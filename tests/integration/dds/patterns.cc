#include "patterns.h"

#include <dds/dds.h>

#include <chrono>
#include <memory>

#include "dds/echo_types.h"
#include "dds/endpoint.h"
#include "dds/json.h"

namespace rockex::test {
namespace {
using dds::CopyString;

template <class Seq>
void FillSeq(Seq& s, uint32_t n, double base) {
  using V = std::remove_pointer_t<decltype(s._buffer)>;
  s._buffer = static_cast<V*>(dds_alloc(sizeof(V) * n));
  s._length = s._maximum = n;
  s._release = true;
  for (uint32_t i = 0; i < n; ++i) s._buffer[i] = static_cast<V>(base + i * 1.25);
}
double D(int k, int f) { return k * 1000.0 + f + 0.125 * f; }

void Fill(rockex_RockPose& s, int k) {
  s.body_id = k + 1; s.stamp_ns = 1700000000000000000LL + k; s.frame_number = 42u + k; s.x_m = D(k, 1);
  s.z_m = -D(k, 2); s.theta_rad = 0.5 + k; s.mean_error_m = 1e-4 * (k + 1); s.tracking_valid = (k % 2) == 0;
}
void Fill(rockex_BucketState& s, int k) {
  s.stamp_ns = 123456789 + k; s.x_m = D(k, 1); s.z_m = D(k, 2); s.theta_rad = D(k, 3); s.vx_mps = D(k, 4);
  s.vz_mps = D(k, 5); s.omega_radps = D(k, 6); s.mode = rockex_BUCKET_STOPPING; s.active_command_id = 7u + k;
  s.last_completed_command_id = 6u + k; s.last_rejected_command_id = 3u; CopyString(s.reason, "dx beyond limit " + std::to_string(k));
}
void Fill(rockex_BucketCommand& s, int k) {
  s.command_id = 99u + k; s.kind = rockex_COMMAND_ABSOLUTE; s.dx_m = D(k, 1); s.dz_m = D(k, 2); s.dtheta_rad = D(k, 3);
  s.duration_s = 1.0; s.issued_ns = -5 - k; CopyString(s.source, "optimizer");
}
void Fill(rockex_ArmSetpoint& s, int k) {
  s.seq = 1u + k; s.x_m = D(k, 1); s.z_m = D(k, 2); s.theta_rad = D(k, 3); s.vx_mps = D(k, 4); s.vz_mps = D(k, 5);
  s.omega_radps = D(k, 6); s.dt_s = 0.008;
}
void Fill(rockex_ArmFeedback& s, int k) {
  s.seq = 5u + k; s.stamp_ns = 77 + k; s.x_m = D(k, 1); s.z_m = D(k, 2); s.theta_rad = D(k, 3); s.fault = true;
  CopyString(s.reason, "joint 3 torque");
}
void Fill(rockex_GroundTruth& s, int k) {
  s.stamp_ns = 11 + k; s.episode = 3u + k; s.rock_x_m = D(k, 1); s.rock_z_m = D(k, 2); s.rock_theta_rad = D(k, 3);
  s.rock_length_m = 0.18; s.bucket_x_m = D(k, 4); s.bucket_z_m = D(k, 5); s.bucket_theta_rad = D(k, 6);
  s.rock_in_bucket = true; s.rock_clearance_m = -0.01; s.at_rest = k % 2 == 1;
}
void Fill(rockex_EpisodeEvent& s, int k) {
  s.episode = 4u + k; s.kind = rockex_EPISODE_END; s.stamp_ns = 99 + k; CopyString(s.scenario, "disturbed");
  CopyString(s.rock_id, "train_large"); s.rock_length_m = 0.18; s.seed = 0xdeadbeefcafeULL + k; CopyString(s.outcome, "success");
}
void Fill(rockex_SimResetRequest& s, int k) {
  s.client_id = 0x1234u + k; s.seq = 9u; CopyString(s.target_server, "sim-1"); s.episode = 2u; s.soil = rockex_SOIL_DISTURBED;
  CopyString(s.rock_id, "random"); s.seed = 17u + k; s.rock_x_m = D(k, 1); s.bucket_x_m = D(k, 2); s.bucket_z_m = D(k, 3);
  s.bucket_theta_rad = D(k, 4);
}
void Fill(rockex_SimResetReply& s, int k) {
  s.client_id = 0x4321u + k; s.seq = 10u; CopyString(s.server_id, "sim-1"); s.status = -3; CopyString(s.error, "settling diverged");
  s.rock_x_m = D(k, 1); s.rock_z_m = D(k, 2); s.rock_theta_rad = D(k, 3); s.rock_length_m = D(k, 4);
  s.soil_surface_z_m = D(k, 5); s.settle_wall_s = D(k, 6);
}
void Fill(rockex_RockEstimate& s, int k) {
  s.stamp_ns = 5 + k; s.step = 12u; s.command_id = 13u + k;
  for (int i = 0; i < 5; ++i) s.mean[i] = D(k, i);
  for (int i = 0; i < 25; ++i) s.covariance[i] = D(k, 10 + i);
  for (int i = 0; i < 3; ++i) s.innovation[i] = -D(k, i);
  s.nis = 2.5; s.updated = true; s.stale = false; CopyString(s.model_server_id, "model-a"); s.model_version = 3u;
  CopyString(s.reason, ""); s.note = rockex_ESTIMATE_GATED; s.command_seen = k % 2 == 0;
}
void Fill(rockex_ControllerState& s, int k) {
  s.stamp_ns = 8 + k; s.episode = 1u; s.stage = rockex_STAGE_ENGAGE; s.step = 4u + k; s.command_id = 55u; s.phi_rad = D(k, 1);
  s.dl_m = 0.02; s.dtheta_rad = D(k, 2);
  for (int i = 0; i < 3; ++i) { s.predicted_mean[i] = D(k, 3 + i); s.predicted_variance[i] = D(k, 6 + i); }
  s.cost = D(k, 9); s.r_r_m = D(k, 10); s.round_trips = 2u; CopyString(s.reason, "engage");
  s.note = rockex_DECISION_STALE_ESTIMATE;
}
void Fill(rockex_ModelStatus& s, int k) {
  CopyString(s.server_id, "model-" + std::to_string(k)); s.stamp_ns = 1 + k; s.ready = true; CopyString(s.model_id, "abc123");
  s.model_version = 2u; s.training_size = 500u;
  s.model_kind = k % 2 == 0 ? rockex_MODEL_SPARSE_VARIATIONAL : rockex_MODEL_EXACT; s.inducing_size = k % 2 == 0 ? 128u : 0u;
  s.max_batch = 4096u; s.requests_served = 1000u + k; s.load_rps = 12.5;
  for (int i = 0; i < 8; ++i) { s.input_min[i] = D(k, i); s.input_max[i] = D(k, 8 + i); }
}
void Fill(rockex_PredictRequest& s, int k) {
  s.client_id = 0xabcdu + k; s.seq = 77u; CopyString(s.target_server, "model-a"); s.n_points = 3u; s.want_gradient = true;
  FillSeq(s.inputs, 24, D(k, 1));
}
void Fill(rockex_PredictReply& s, int k) {
  s.client_id = 0xabcdu + k; s.seq = 77u; CopyString(s.server_id, "model-a"); s.status = 0; CopyString(s.error, "");
  CopyString(s.model_id, "abc123"); s.model_version = 2u; s.n_points = 2u; FillSeq(s.mean, 6, D(k, 1));
  FillSeq(s.variance, 6, D(k, 2)); FillSeq(s.mean_gradient, 48, D(k, 3)); FillSeq(s.variance_gradient, 48, D(k, 4));
}
void Fill(rockex_ModelReloadRequest& s, int k) {
  s.client_id = 0x99u + k; s.seq = 3u; CopyString(s.target_server, "model-b"); CopyString(s.model_path, "/models/m" + std::to_string(k) + ".pb");
}
void Fill(rockex_ModelReloadReply& s, int k) {
  s.client_id = 0x99u + k; s.seq = 3u; CopyString(s.server_id, "model-b"); s.status = 2; CopyString(s.error, "truncated file");
  CopyString(s.model_id, "fnv1a64:0011"); s.model_version = 4u + k; s.training_size = 1000u;
}
void Fill(rockex_EchoRequest& s, int k) {
  s.client_id = 0x77u + k; s.seq = 1u; CopyString(s.target_server, ""); s.value = -k; FillSeq(s.payload, 16, 1.0);
}
void Fill(rockex_EchoReply& s, int k) {
  s.client_id = 0x77u + k; s.seq = 1u; CopyString(s.server_id, "echo"); s.status = 1; CopyString(s.error, "x");
  s.value = k; FillSeq(s.payload, 4, 2.0);
}

template <class T>
TypeCase Case() {
  TypeCase c;
  c.topic = dds::TopicTraits<T>::kTopic;
  c.expected = [](int k) {
    dds::Owned<T> s;
    Fill(*s, k);
    return dds::ToJson(*s);
  };
  c.publish = [](const dds::Participant& p, const std::string& partition, int k, uint32_t readers) {
    dds::Writer<T> w(p, partition, dds::profile::Status(4));
    w.WaitForReaders(readers, std::chrono::seconds(10));
    dds::Owned<T> s;
    Fill(*s, k);
    w.Write(*s);
    // Let reliable delivery finish before the writer goes away.
    dds_wait_for_acks(w.get(), DDS_SECS(5));
  };
  c.subscribe = [](const dds::Participant& p, const std::string& partition) {
    auto r = std::make_shared<dds::Reader<T>>(p, partition, dds::profile::Status(4));
    return std::function<void(std::vector<nlohmann::json>&)>([r](std::vector<nlohmann::json>& out) {
      for (auto& s : r->TakeValid()) out.push_back(dds::ToJson(*s));
    });
  };
  return c;
}
}  // namespace

const std::vector<TypeCase>& AllTypes() {
  static const std::vector<TypeCase> cases = {
      Case<rockex_RockPose>(),        Case<rockex_BucketState>(),     Case<rockex_BucketCommand>(),
      Case<rockex_ArmSetpoint>(),     Case<rockex_ArmFeedback>(),     Case<rockex_GroundTruth>(),
      Case<rockex_EpisodeEvent>(),    Case<rockex_SimResetRequest>(), Case<rockex_SimResetReply>(),
      Case<rockex_RockEstimate>(),    Case<rockex_ControllerState>(), Case<rockex_ModelStatus>(),
      Case<rockex_PredictRequest>(),  Case<rockex_PredictReply>(),    Case<rockex_ModelReloadRequest>(),
      Case<rockex_ModelReloadReply>(), Case<rockex_EchoRequest>(),
      Case<rockex_EchoReply>(),
  };
  return cases;
}

}  // namespace rockex::test
