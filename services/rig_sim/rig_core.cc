// The simulated rig's logic (protocol in rig_core.h).
#include "services/rig_sim/rig_core.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rockex::rig_sim {
namespace {

RigConfig Validated(RigConfig c) {
  if (!(c.max_step_m > 0.0) || !std::isfinite(c.max_step_m)) throw std::invalid_argument("max_step_m must be > 0");
  if (!(c.max_step_rad > 0.0) || !std::isfinite(c.max_step_rad)) {
    throw std::invalid_argument("max_step_rad must be > 0");
  }
  if (c.truth_every_steps < 1) throw std::invalid_argument("truth_every_steps must be >= 1");
  if (!std::isfinite(c.default_rock_x_m)) throw std::invalid_argument("default_rock_x_m must be finite");
  return c;
}

template <class... Args>
std::string Fmt(const char* fmt, Args... args) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

}  // namespace

RigCore::RigCore(RigConfig config)
    : config_(Validated(std::move(config))), world_(config_.world), mocap_(config_.mocap) {}

sim::Scenario RigCore::ToScenario(const ResetRequest& r) const {
  if (r.rock_id.empty()) throw std::invalid_argument("rock_id is empty");
  sim::Scenario s;
  s.soil = r.soil;
  s.rock_id = r.rock_id;
  s.seed = r.seed;
  s.rock_x_m = std::isnan(r.rock_x_m) ? config_.default_rock_x_m : r.rock_x_m;
  if (!std::isnan(r.bucket_x_m) && !std::isnan(r.bucket_z_m) && !std::isnan(r.bucket_theta_rad)) {
    s.bucket_start = sim::Pose2{r.bucket_x_m, r.bucket_z_m, r.bucket_theta_rad};
  }
  return s;
}

ResetOutcome RigCore::Reset(const ResetRequest& request) {
  ResetOutcome out;
  sim::Scenario scenario;
  const std::optional<sim::Pose2> before = has_scene_ ? std::optional<sim::Pose2>(world_.BucketPose()) : std::nullopt;
  try {
    scenario = ToScenario(request);
    out.result = world_.Reset(scenario);  // validates before it changes anything
  } catch (const std::invalid_argument& e) {
    out.status = kResetBadRequest;
    out.error = e.what();
    return out;
  }
  has_scene_ = true;
  pre_reset_pose_ = before;
  ++counters_.resets;
  if (!out.result.settled) {
    out.status = kResetNotSettled;
    out.error = "scene did not settle within settle_max_s";
  }
  episode_ = request.episode;
  if (before) clock_ns_ += kResetClockStepNs;  // a scene is replaced: see rig_core.h
  steps_since_truth_ = 0;
  rock_path_.clear();
  bucket_path_.clear();
  begin_ = rig::EpisodeEvent{episode_, rig::EpisodeEventKind::kBegin, clock_ns_, sim::ToString(scenario.soil),
                             out.result.rock.id, out.result.rock.length_m, scenario.seed, ""};
  out.begin = begin_;
  out.truth = Truth();
  out.soil = Soil();
  out.pose_report = PoseReport();
  mocap_.Restart(clock_ns_, scenario.seed);  // the scene's noise, whatever the episode's number
  out.mocap = mocap_.Force(clock_ns_, out.truth.rock);
  return out;
}

ArmFeedback RigCore::PoseReport() const {
  ArmFeedback f;
  f.seq = 0;
  f.stamp_ns = clock_ns_;
  f.pose = ToArmPose(world_.BucketPose());  // logic_error before the first Reset
  return f;
}

ArmFeedback RigCore::Refuse(const ArmSetpoint& s, std::string reason) {
  ++counters_.faults;
  ArmFeedback f;
  f.seq = s.seq;
  f.stamp_ns = clock_ns_;
  f.pose = ToArmPose(world_.BucketPose());
  f.fault = true;
  f.reason = std::move(reason);
  return f;
}

StepOutcome RigCore::OnSetpoint(const ArmSetpoint& s) {
  if (!has_scene_) throw std::logic_error("RigCore::OnSetpoint before the first Reset");
  StepOutcome out;
  if (s.seq == 0) {
    out.feedback = PoseReport();
    return out;
  }
  const sim::Pose2 now = world_.BucketPose();
  const sim::Pose2 target = ToPose2(s.pose);
  if (!std::isfinite(s.dt_s) || !(s.dt_s > 0.0 && s.dt_s <= 1.0)) {
    out.feedback = Refuse(s, Fmt("refused setpoint %llu: dt_s %g outside (0, 1] s", static_cast<unsigned long long>(s.seq), s.dt_s));
    return out;
  }
  if (!std::isfinite(target.x_m) || !std::isfinite(target.z_m) || !std::isfinite(target.theta_rad)) {
    out.feedback = Refuse(s, Fmt("refused setpoint %llu: non-finite pose", static_cast<unsigned long long>(s.seq)));
    return out;
  }
  // Within one servo step of `from` (false for NaN).
  auto within_step = [&](const sim::Pose2& from) {
    return std::hypot(target.x_m - from.x_m, target.z_m - from.z_m) <= config_.max_step_m &&
           std::abs(target.theta_rad - from.theta_rad) <= config_.max_step_rad;
  };
  const double jump_m = std::hypot(target.x_m - now.x_m, target.z_m - now.z_m);
  const double jump_rad = std::abs(target.theta_rad - now.theta_rad);
  if (pre_reset_pose_) {
    if (!within_step(now) && within_step(*pre_reset_pose_)) {
      out.feedback = PoseReport();  // in flight across the reset: tell the driver again where the bucket is
      return out;
    }
    pre_reset_pose_.reset();
  }
  std::string refusal;
  if (!(jump_m <= config_.max_step_m)) {
    refusal = Fmt("refused setpoint %llu: jump %.4f m > max step %.4f m", static_cast<unsigned long long>(s.seq), jump_m,
                  config_.max_step_m);
  } else if (!(jump_rad <= config_.max_step_rad)) {
    refusal =
        Fmt("refused setpoint %llu: jump %.4f rad > max step %.4f rad", static_cast<unsigned long long>(s.seq),
            jump_rad, config_.max_step_rad);
  }
  const auto w0 = std::chrono::steady_clock::now();
  world_.Step(refusal.empty() ? target : now, s.dt_s);  // a refused jump holds still for dt_s
  counters_.step_wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  ++counters_.steps;
  clock_ns_ += std::llround(s.dt_s * 1e9);
  if (refusal.empty()) {
    out.feedback.seq = s.seq;
    out.feedback.stamp_ns = clock_ns_;
    out.feedback.pose = ToArmPose(world_.BucketPose());
  } else {
    out.feedback = Refuse(s, std::move(refusal));
  }
  if (++steps_since_truth_ >= config_.truth_every_steps) {
    steps_since_truth_ = 0;
    out.truth = Truth();
  } else if (s.last) {
    out.truth = Truth();
    out.truth->at_rest = true;
  }
  if (s.last) out.soil = Soil();
  out.mocap = mocap_.AfterStep(clock_ns_, world_.RockPose());
  if (!out.mocap && s.last) out.mocap = mocap_.Flush(clock_ns_, world_.RockPose());
  return out;
}

StepOutcome RigCore::Idle() {
  StepOutcome out;
  if (!has_scene_) return out;
  out.feedback = PoseReport();
  out.mocap = mocap_.Force(clock_ns_, world_.RockPose());
  return out;
}

SoilProfileOut RigCore::Soil() const {
  SoilProfileOut p;
  p.stamp_ns = clock_ns_;
  p.episode = episode_;
  p.dx_m = config_.world.pit.length_m / static_cast<double>(kSoilProfilePoints);
  p.x0_m = p.dx_m / 2;
  p.height_m = world_.SurfaceProfile(p.x0_m, p.dx_m, kSoilProfilePoints);
  return p;
}

TruthOut RigCore::Truth() {
  const sim::GroundTruthState s = world_.State();
  TruthOut t;
  t.stamp_ns = clock_ns_;
  t.episode = episode_;
  t.rock = s.rock;
  t.rock_length_m = s.rock_length_m;
  t.bucket = s.bucket;
  t.rock_in_bucket = s.rock_in_bucket;
  t.rock_clearance_m = s.rock_clearance_m;
  if (rock_path_.size() < config_.max_trajectory_points) {
    rock_path_.push_back({s.rock.x_m, s.rock.z_m});
    bucket_path_.push_back({s.bucket.x_m, s.bucket.z_m});
  }
  return t;
}

}  // namespace rockex::rig_sim
