// Each rig message survives plain -> DDS -> plain unchanged, field for
// field, and every enumerator maps to the IDL enumerator of the same name.
#include "dds/rig_convert.h"

#include <gtest/gtest.h>

#include <string>

#include "dds/json.h"
#include "dds/sample.h"

namespace rockex::dds {
namespace {

// "COMMAND_STOP" ends with "STOP": the IDL name of the enumerator.
bool EndsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

TEST(RigConvertTest, RockPoseRoundTrip) {
  rig::RockPose in;
  in.body_id = 7;
  in.stamp_ns = -123'456'789'012;
  in.frame_number = 0xFFFF'FFFF'0001ull;
  in.x_m = 0.5;
  in.z_m = -0.25;
  in.theta_rad = 3.0;
  in.mean_error_m = 1e-4;
  in.tracking_valid = false;
  Owned<rockex_RockPose> m;
  ToDds(in, *m);
  EXPECT_EQ(m->frame_number, in.frame_number);
  const rig::RockPose out = FromDds(*m);
  EXPECT_EQ(out.body_id, in.body_id);
  EXPECT_EQ(out.stamp_ns, in.stamp_ns);
  EXPECT_EQ(out.frame_number, in.frame_number);
  EXPECT_EQ(out.x_m, in.x_m);
  EXPECT_EQ(out.z_m, in.z_m);
  EXPECT_EQ(out.theta_rad, in.theta_rad);
  EXPECT_EQ(out.mean_error_m, in.mean_error_m);
  EXPECT_EQ(out.tracking_valid, in.tracking_valid);
}

TEST(RigConvertTest, BucketStateRoundTripForEveryMode) {
  for (int k = 0; k <= static_cast<int>(rig::BucketMode::kFault); ++k) {
    rig::BucketState in;
    in.stamp_ns = 42 + k;
    in.x_m = 0.1;
    in.z_m = 0.2;
    in.theta_rad = 0.3;
    in.vx_mps = 0.4;
    in.vz_mps = 0.5;
    in.omega_radps = 0.6;
    in.mode = static_cast<rig::BucketMode>(k);
    in.active_command_id = 11;
    in.last_completed_command_id = 10;
    in.last_rejected_command_id = 9;
    in.reason = "stale command";
    Owned<rockex_BucketState> m;
    ToDds(in, *m);
    EXPECT_TRUE(EndsWith(ToString(m->mode), rig::ToString(in.mode))) << ToString(m->mode);
    const rig::BucketState out = FromDds(*m);
    EXPECT_EQ(out.stamp_ns, in.stamp_ns);
    EXPECT_EQ(out.x_m, in.x_m);
    EXPECT_EQ(out.z_m, in.z_m);
    EXPECT_EQ(out.theta_rad, in.theta_rad);
    EXPECT_EQ(out.vx_mps, in.vx_mps);
    EXPECT_EQ(out.vz_mps, in.vz_mps);
    EXPECT_EQ(out.omega_radps, in.omega_radps);
    EXPECT_EQ(out.mode, in.mode);
    EXPECT_EQ(out.active_command_id, in.active_command_id);
    EXPECT_EQ(out.last_completed_command_id, in.last_completed_command_id);
    EXPECT_EQ(out.last_rejected_command_id, in.last_rejected_command_id);
    EXPECT_EQ(out.reason, in.reason);
  }
}

TEST(RigConvertTest, BucketStateReasonIsTruncatedToItsBound) {
  rig::BucketState in;
  in.reason = std::string(300, 'r');
  Owned<rockex_BucketState> m;
  ToDds(in, *m);
  EXPECT_EQ(FromDds(*m).reason, std::string(128, 'r'));  // string<128>
}

TEST(RigConvertTest, BucketCommandRoundTripForEveryKind) {
  for (int k = 0; k <= static_cast<int>(rig::CommandKind::kClearFault); ++k) {
    rig::BucketCommand in;
    in.command_id = 1000 + static_cast<uint64_t>(k);
    in.kind = static_cast<rig::CommandKind>(k);
    in.dx_m = 0.02;
    in.dz_m = -0.01;
    in.dtheta_rad = 0.05;
    in.duration_s = 1.0;
    in.issued_ns = 5'000'000'000;
    in.source = "optimizer";
    Owned<rockex_BucketCommand> m;
    ToDds(in, *m);
    EXPECT_TRUE(EndsWith(ToString(m->kind), rig::ToString(in.kind))) << ToString(m->kind);
    const rig::BucketCommand out = FromDds(*m);
    EXPECT_EQ(out.command_id, in.command_id);
    EXPECT_EQ(out.kind, in.kind);
    EXPECT_EQ(out.dx_m, in.dx_m);
    EXPECT_EQ(out.dz_m, in.dz_m);
    EXPECT_EQ(out.dtheta_rad, in.dtheta_rad);
    EXPECT_EQ(out.duration_s, in.duration_s);
    EXPECT_EQ(out.issued_ns, in.issued_ns);
    EXPECT_EQ(out.source, in.source);
  }
}

TEST(RigConvertTest, EpisodeEventRoundTripForBothKinds) {
  for (const auto kind : {rig::EpisodeEventKind::kBegin, rig::EpisodeEventKind::kEnd}) {
    rig::EpisodeEvent in;
    in.episode = 12;
    in.kind = kind;
    in.stamp_ns = 80'001'000'000;
    in.scenario = "disturbed";
    in.rock_id = "train_large";
    in.rock_length_m = 0.17;
    in.seed = 99;
    in.outcome = kind == rig::EpisodeEventKind::kEnd ? "success" : "";
    Owned<rockex_EpisodeEvent> m;
    ToDds(in, *m);
    EXPECT_EQ(m->kind, kind == rig::EpisodeEventKind::kBegin ? rockex_EPISODE_BEGIN : rockex_EPISODE_END);
    const rig::EpisodeEvent out = FromDds(*m);
    EXPECT_EQ(out.episode, in.episode);
    EXPECT_EQ(out.kind, in.kind);
    EXPECT_EQ(out.begin(), kind == rig::EpisodeEventKind::kBegin);
    EXPECT_EQ(out.stamp_ns, in.stamp_ns);
    EXPECT_EQ(out.scenario, in.scenario);
    EXPECT_EQ(out.rock_id, in.rock_id);
    EXPECT_EQ(out.rock_length_m, in.rock_length_m);
    EXPECT_EQ(out.seed, in.seed);
    EXPECT_EQ(out.outcome, in.outcome);
  }
}

TEST(RigConvertTest, RockEstimateRoundTripForEveryNote) {
  for (int k = 0; k <= static_cast<int>(rig::EstimateNote::kUpdateFailed); ++k) {
    rig::RockEstimate in;
    in.stamp_ns = 3'000'000'000;
    in.step = 4;
    in.command_id = 17;
    for (int i = 0; i < 5; ++i) in.mean(i) = 0.1 * (i + 1);
    for (int r = 0; r < 5; ++r) {
      for (int c = 0; c < 5; ++c) in.covariance(r, c) = r * 10 + c;  // not symmetric: checks row-major order
    }
    in.innovation = Eigen::Vector3d(1e-3, -2e-3, 3e-3);
    in.nis = 2.5;
    in.updated = true;
    in.stale = k % 2 == 0;
    in.model_server_id = "ms-1";
    in.model_version = 3;
    in.reason = "gated";
    in.note = static_cast<rig::EstimateNote>(k);
    in.command_seen = false;
    Owned<rockex_RockEstimate> m;
    ToDds(in, *m);
    EXPECT_EQ(m->covariance[1 * 5 + 2], 12.0);
    EXPECT_EQ(static_cast<int>(m->note), k);
    const rig::RockEstimate out = FromDds(*m);
    EXPECT_EQ(out.stamp_ns, in.stamp_ns);
    EXPECT_EQ(out.step, in.step);
    EXPECT_EQ(out.command_id, in.command_id);
    EXPECT_EQ(out.mean, in.mean);
    EXPECT_EQ(out.covariance, in.covariance);
    EXPECT_EQ(out.innovation, in.innovation);
    EXPECT_EQ(out.nis, in.nis);
    EXPECT_EQ(out.updated, in.updated);
    EXPECT_EQ(out.stale, in.stale);
    EXPECT_EQ(out.model_server_id, in.model_server_id);
    EXPECT_EQ(out.model_version, in.model_version);
    EXPECT_EQ(out.reason, in.reason);
    EXPECT_EQ(out.note, in.note);
    EXPECT_EQ(out.command_seen, in.command_seen);
  }
}

TEST(RigConvertTest, ControllerStateRoundTripForEveryStageAndNote) {
  for (int k = 0; k <= static_cast<int>(rig::DecisionNote::kEpisodeEnd); ++k) {
    rig::ControllerState in;
    in.stamp_ns = 7'000'000'000 + k;
    in.episode = 4;
    in.stage = static_cast<rig::ControllerStage>(k % 6);
    in.step = 12;
    in.command_id = 99;
    in.phi_rad = -0.3;
    in.dl_m = 0.02;
    in.dtheta_rad = 0.01;
    in.predicted_mean = Eigen::Vector3d(1e-3, 2e-3, -3e-3);
    in.predicted_variance = Eigen::Vector3d(1e-6, 2e-6, 3e-6);
    in.cost = 0.5;
    in.r_r_m = 0.04;
    in.round_trips = 8;
    in.reason = "engage";
    in.note = static_cast<rig::DecisionNote>(k);
    Owned<rockex_ControllerState> m;
    ToDds(in, *m);
    const char* const stages[] = {"IDLE", "APPROACH", "ENGAGE", "SCOOP", "DONE", "FAILED"};  // in order
    EXPECT_TRUE(EndsWith(ToString(m->stage), stages[k % 6])) << ToString(m->stage);
    EXPECT_EQ(static_cast<int>(m->note), k);
    const rig::ControllerState out = FromDds(*m);
    EXPECT_EQ(out.stamp_ns, in.stamp_ns);
    EXPECT_EQ(out.episode, in.episode);
    EXPECT_EQ(out.stage, in.stage);
    EXPECT_EQ(out.step, in.step);
    EXPECT_EQ(out.command_id, in.command_id);
    EXPECT_EQ(out.phi_rad, in.phi_rad);
    EXPECT_EQ(out.dl_m, in.dl_m);
    EXPECT_EQ(out.dtheta_rad, in.dtheta_rad);
    EXPECT_EQ(out.predicted_mean, in.predicted_mean);
    EXPECT_EQ(out.predicted_variance, in.predicted_variance);
    EXPECT_EQ(out.cost, in.cost);
    EXPECT_EQ(out.r_r_m, in.r_r_m);
    EXPECT_EQ(out.round_trips, in.round_trips);
    EXPECT_EQ(out.reason, in.reason);
    EXPECT_EQ(out.note, in.note);
  }
}

// An enum value from the wire that the IDL does not name (a peer built from
// another IDL, a corrupt sample) is an error the caller can count, never an
// unnamed enumerator: before, a BucketCommand of kind 4 read as an unnamed
// CommandKind, which the arm driver would have executed as an ABSOLUTE move.
TEST(RigConvertTest, AnEnumValueTheIdlDoesNotNameIsAnError) {
  std::string error;
  Owned<rockex_BucketCommand> c;
  c->kind = static_cast<rockex_CommandKind>(rockex_COMMAND_CLEAR_FAULT + 1);
  EXPECT_FALSE(FromDds(*c, error).has_value());
  EXPECT_EQ(error, "BucketCommand.kind 4 is not a CommandKind (0..3)");
  EXPECT_THROW(FromDds(*c), BadSample);
  c->kind = static_cast<rockex_CommandKind>(-1);
  EXPECT_FALSE(FromDds(*c, error).has_value());

  Owned<rockex_BucketState> b;
  b->mode = static_cast<rockex_BucketMode>(rockex_BUCKET_FAULT + 1);
  EXPECT_FALSE(FromDds(*b, error).has_value());
  EXPECT_EQ(error, "BucketState.mode 5 is not a BucketMode (0..4)");
  EXPECT_THROW(FromDds(*b), BadSample);

  Owned<rockex_EpisodeEvent> e;
  e->kind = static_cast<rockex_EpisodeEventKind>(2);  // was read as END
  EXPECT_FALSE(FromDds(*e, error).has_value());
  EXPECT_NE(error.find("EpisodeEvent.kind 2"), std::string::npos) << error;

  Owned<rockex_RockEstimate> r;
  r->note = static_cast<rockex_EstimateNote>(rockex_ESTIMATE_UPDATE_FAILED + 1);  // was read as UPDATED
  EXPECT_FALSE(FromDds(*r, error).has_value());
  EXPECT_NE(error.find("RockEstimate.note"), std::string::npos) << error;

  Owned<rockex_ControllerState> s;
  s->stage = static_cast<rockex_ControllerStage>(rockex_STAGE_FAILED + 1);
  EXPECT_FALSE(FromDds(*s, error).has_value());
  EXPECT_NE(error.find("ControllerState.stage"), std::string::npos) << error;
  s->stage = rockex_STAGE_DONE;
  s->note = static_cast<rockex_DecisionNote>(rockex_DECISION_EPISODE_END + 1);
  EXPECT_FALSE(FromDds(*s, error).has_value());
  EXPECT_NE(error.find("ControllerState.note"), std::string::npos) << error;

  // The highest named value of each still converts.
  c->kind = rockex_COMMAND_CLEAR_FAULT;
  ASSERT_TRUE(FromDds(*c, error).has_value());
  EXPECT_EQ(FromDds(*c, error)->kind, rig::CommandKind::kClearFault);
  b->mode = rockex_BUCKET_FAULT;
  EXPECT_EQ(FromDds(*b).mode, rig::BucketMode::kFault);
}

}  // namespace
}  // namespace rockex::dds
