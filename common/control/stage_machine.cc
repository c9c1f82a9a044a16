// Fig. 3 capture stage machine.
#include "control/stage_machine.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::control {

const char* ToString(Stage stage) {
  switch (stage) {
    case Stage::kIdle: return "IDLE";
    case Stage::kApproach: return "APPROACH";
    case Stage::kEngage: return "ENGAGE";
    case Stage::kScoop: return "SCOOP";
    case Stage::kDone: return "DONE";
    case Stage::kFailed: return "FAILED";
  }
  return "UNKNOWN";
}

StageMachine::StageMachine(StageMachineConfig config, std::unique_ptr<EngagePolicy> policy)
    : config_(std::move(config)), policy_(std::move(policy)) {
  if (!policy_) throw std::invalid_argument("StageMachine: null engage policy");
  const ApproachConfig& a = config_.approach;
  if (!(a.tolerance_m > 0.0) || !(a.duration_s > 0.0) || a.max_steps < 1 || !std::isfinite(a.offset_x_m) ||
      !std::isfinite(a.offset_z_m) || !std::isfinite(a.theta_b_rad)) {
    throw std::invalid_argument("StageMachine: invalid approach config");
  }
  if (config_.max_steps < 1 || config_.max_lost_steps < 0 || config_.max_stale_steps < 0) {
    throw std::invalid_argument("StageMachine: invalid step limits");
  }
  if (!(config_.scoop_align_z_gain >= 0.0) || !std::isfinite(config_.scoop_align_z_gain) ||
      !(config_.scoop_align_z_max_m >= 0.0) || !std::isfinite(config_.scoop_align_z_max_m)) {
    throw std::invalid_argument("StageMachine: scoop_align_z gain and max must be finite and >= 0");
  }
  if (std::isnan(config_.scoop_lift_above_m) || !std::isfinite(config_.scoop_lift_to_m) ||
      !(config_.scoop_lift_duration_s > 0.0) || !std::isfinite(config_.scoop_lift_duration_s) ||
      (std::isfinite(config_.scoop_lift_above_m) && config_.scoop_lift_to_m > config_.scoop_lift_above_m) ||
      std::isinf(config_.scoop_lift_advance_m) || std::abs(config_.scoop_lift_advance_m) > 0.1) {
    throw std::invalid_argument(
        "StageMachine: scoop lift: threshold not NaN, target finite and at most the threshold, duration > 0, "
        "advance NaN or within +-0.1 m");
  }
  if (config_.scoop_moves.empty()) throw std::invalid_argument("StageMachine: empty scoop sequence");
  for (const BucketMove& m : config_.scoop_moves) {
    if (m.kind != MoveKind::kRelative || !(m.duration_s > 0.0)) {
      throw std::invalid_argument("StageMachine: scoop moves must be relative with duration > 0");
    }
  }
}

void StageMachine::Reset() {
  stage_ = Stage::kIdle;
  steps_ = approach_moves_ = engage_steps_ = lost_steps_ = stale_steps_ = 0;
  scoop_index_ = 0;
  scoop_lift_m_ = 0.0;
  scoop_lifted_ = false;
}

Decision StageMachine::Make(Stage stage, BucketMove move, std::string reason, double r_r_m) {
  stage_ = stage;
  Decision d;
  d.stage = stage;
  d.command = move;
  d.reason = std::move(reason);
  d.step = steps_;
  d.r_r_m = r_r_m;
  return d;
}

Decision StageMachine::Fail(std::string reason, double r_r_m) {
  BucketMove stop;
  stop.kind = MoveKind::kStop;
  return Make(Stage::kFailed, stop, std::move(reason), r_r_m);
}

Decision StageMachine::Stop(std::string reason, double r_r_m) {
  ++stale_steps_;
  if (stale_steps_ > config_.max_stale_steps) return Fail(reason + " for too long", r_r_m);
  BucketMove stop;
  stop.kind = MoveKind::kStop;
  return Make(stage_, stop, std::move(reason), r_r_m);
}

Decision StageMachine::Next(const ControllerInputs& in) {
  if (stage_ == Stage::kDone) return Make(stage_, {}, "episode done", std::nan(""));
  if (stage_ == Stage::kFailed) {
    BucketMove stop;
    stop.kind = MoveKind::kStop;
    return Make(stage_, stop, "episode failed", std::nan(""));
  }
  const bool have_estimate = in.has_estimate && in.estimate.allFinite();
  const double r_r = have_estimate ? std::hypot(in.estimate(ukf::kXrb), in.estimate(ukf::kZrb)) : std::nan("");
  if (in.bucket_fault) return Fail("bucket fault", r_r);
  if (steps_ >= config_.max_steps) return Fail("step limit reached", r_r);
  ++steps_;
  if (!in.has_bucket || in.bucket_stale) return Stop("bucket state stale", r_r);
  if (!std::isfinite(in.bucket.x_m) || !std::isfinite(in.bucket.z_m) || !std::isfinite(in.bucket.theta_rad)) {
    return Stop("bucket state not finite", r_r);
  }

  const bool needs_estimate =
      stage_ == Stage::kIdle || stage_ == Stage::kApproach || (stage_ == Stage::kEngage && policy_->NeedsEstimate());
  if (needs_estimate) {
    if (!have_estimate || in.estimate_stale) return Stop("estimate stale", r_r);
    if (!in.estimate_updated) {
      ++lost_steps_;
      if (lost_steps_ > config_.max_lost_steps) return Fail("rock lost: tracking lost for too long", r_r);
    } else {
      lost_steps_ = 0;
    }
  }
  stale_steps_ = 0;

  const ApproachConfig& a = config_.approach;
  if (stage_ == Stage::kIdle || stage_ == Stage::kApproach) {
    const double ex = in.estimate(ukf::kXrb) - a.offset_x_m;
    const double ez = in.estimate(ukf::kZrb) - a.offset_z_m;
    const bool reached = stage_ == Stage::kApproach && std::abs(ex) < a.tolerance_m && std::abs(ez) < a.tolerance_m;
    if (!reached) {
      if (approach_moves_ >= a.max_steps) return Fail("approach did not reach the rock", r_r);
      ++approach_moves_;
      // x_rb = x_rock - x_bucket: moving the bucket by (ex, ez) sets x_rb to the offset.
      BucketMove move{MoveKind::kAbsolute, in.bucket.x_m + ex, in.bucket.z_m + ez, a.theta_b_rad, a.duration_s};
      return Make(Stage::kApproach, move, "approach: move behind the rock", r_r);
    }
    stage_ = Stage::kEngage;
  }

  if (stage_ == Stage::kEngage) {
    EngageOutcome out = policy_->Step(in, engage_steps_);
    ++engage_steps_;
    switch (out.kind) {
      case EngageOutcome::Kind::kFailed:
        return Fail(out.reason, r_r);
      case EngageOutcome::Kind::kStop: {
        --engage_steps_;  // no motion was made
        Decision d = Stop(out.reason, r_r);
        d.optimization = std::move(out.optimization);
        return d;
      }
      case EngageOutcome::Kind::kMove: {
        Decision d = Make(Stage::kEngage, out.move, out.reason, r_r);
        d.optimization = std::move(out.optimization);
        return d;
      }
      case EngageOutcome::Kind::kCaptured:
        stage_ = Stage::kScoop;
        scoop_index_ = 0;
        scoop_lift_m_ = 0.0;
        scoop_lifted_ = false;
        if (in.estimate(ukf::kZrb) > config_.scoop_lift_above_m) {
          scoop_lift_m_ = std::min(in.estimate(ukf::kZrb) - config_.scoop_lift_to_m, config_.scoop_align_z_max_m);
        }
        break;
    }
  }

  // SCOOP.
  if (scoop_lift_m_ > 0.0) {
    const double dz = scoop_lift_m_;
    scoop_lift_m_ = 0.0;
    scoop_lifted_ = true;
    return Make(Stage::kScoop, {MoveKind::kRelative, 0.0, dz, 0.0, config_.scoop_lift_duration_s},
                "scoop: lift to the rock's height", r_r);
  }
  if (scoop_index_ >= config_.scoop_moves.size()) return Make(Stage::kDone, {}, "scoop complete", r_r);
  BucketMove move = config_.scoop_moves[scoop_index_];
  if (scoop_index_ == 0 && config_.scoop_from_approach_attitude) {
    move.dtheta_rad += config_.approach.theta_b_rad - in.bucket.theta_rad;
  }
  if (scoop_index_ == 0 && scoop_lifted_ && std::isfinite(config_.scoop_lift_advance_m)) {
    move.dx_m = config_.scoop_lift_advance_m;
  }
  if (scoop_index_ == 0 && config_.scoop_align_z_gain > 0.0 && in.has_estimate && !in.estimate_stale) {
    const double m = config_.scoop_align_z_max_m;
    move.dz_m += std::clamp(config_.scoop_align_z_gain * in.estimate(ukf::kZrb), -m, m);
  }
  ++scoop_index_;
  return Make(Stage::kScoop, move, "scoop move " + std::to_string(scoop_index_), r_r);
}

}  // namespace rockex::control
