// Arm driver core: command policy, lock-step setpoints, watchdog, stops.
#include "services/arm_driver/arm_driver_core.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rockex::arm_driver {
namespace {

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

std::string Fmt(const char* fmt, double a, double b = 0.0, double c = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b, c);
  return buf;
}

}  // namespace

ArmDriverCore::ArmDriverCore(const DriverConfig& config)
    : config_(config), traj_(config.limits, config.servo_dt_s) {
  const Workspace& w = config.workspace;
  if (!PositiveFinite(config.max_command_age_s) || !PositiveFinite(config.max_duration_s)) {
    throw std::invalid_argument("ArmDriverCore: max command age and max duration must be finite and > 0");
  }
  if (config.feedback_stale_periods < 1 || config.state_every_steps < 1) {
    throw std::invalid_argument("ArmDriverCore: feedback stale periods and state interval must be >= 1");
  }
  if (!(w.x_min_m < w.x_max_m) || !(w.z_min_m < w.z_max_m) || !(w.theta_min_rad < w.theta_max_rad)) {
    throw std::invalid_argument("ArmDriverCore: workspace needs min < max on every axis");
  }
  if (!PositiveFinite(config.max_tracking_error_m) || !PositiveFinite(config.max_tracking_error_rad)) {
    throw std::invalid_argument("ArmDriverCore: tracking error tolerances must be finite and > 0");
  }
}

std::vector<DriverState> ArmDriverCore::TakeStates() {
  std::vector<DriverState> out;
  out.swap(pending_);
  return out;
}

void ArmDriverCore::SetMode(rig::BucketMode m) {
  if (state_.mode == m) return;
  state_.mode = m;
  if (m != rig::BucketMode::kMoving && m != rig::BucketMode::kStopping) state_.velocity = ArmVelocity{};
  Snapshot();
}

SubmitResult ArmDriverCore::Reject(const Command& c, std::string reason) {
  state_.last_rejected_command_id = c.command_id;
  state_.reason = reason;
  Snapshot();
  return {SubmitOutcome::kRejected, std::move(reason)};
}

SubmitResult ArmDriverCore::Complete(const Command& c) {
  state_.last_completed_command_id = c.command_id;
  state_.reason.clear();
  Snapshot();
  return {SubmitOutcome::kAccepted, {}};
}

SubmitResult ArmDriverCore::Submit(const Command& c) {
  auto it = last_id_by_writer_.find(c.writer);
  if (it != last_id_by_writer_.end() && c.command_id <= it->second) {
    ++ignored_;
    return {SubmitOutcome::kIgnored, "duplicate or out-of-order command id " + std::to_string(c.command_id) +
                                         " (last " + std::to_string(it->second) + ")"};
  }
  if (c.command_id == 0) {
    ++ignored_;
    return {SubmitOutcome::kIgnored, "command id 0 is reserved"};
  }
  last_id_by_writer_[c.writer] = c.command_id;

  if (c.kind == rig::CommandKind::kStop) {
    if (!busy()) return Complete(c);
    stop_command_id_ = c.command_id;
    state_.active_command_id = c.command_id;
    if (state_.mode == rig::BucketMode::kMoving) BeginStop("stopped by command " + std::to_string(c.command_id), false);
    return {SubmitOutcome::kAccepted, {}};
  }

  if (!ready_) return Reject(c, "no arm pose yet: waiting for backend feedback");
  const double age_s = static_cast<double>(state_.stamp_ns - c.issued_ns) * 1e-9;
  if (age_s > config_.max_command_age_s) {
    return Reject(c, Fmt("stale: issued %.3f s ago on the rig clock (max %.3f s)", age_s, config_.max_command_age_s));
  }
  if (-age_s > config_.max_command_age_s) {
    return Reject(c, Fmt("issued %.3f s in the future of the rig clock (max %.3f s)", -age_s,
                         config_.max_command_age_s));
  }

  if (c.kind == rig::CommandKind::kClearFault) {
    if (busy()) return Reject(c, std::string("cannot clear a fault while ") + ToString(state_.mode));
    if (state_.mode == rig::BucketMode::kHolding) {
      traj_.Hold(state_.pose);  // the measured pose: after a fault the setpoint chain may be fiction
      feedback_stale_ = false;
      missed_periods_ = 0;
      awaiting_ = false;
      fault_stop_ = false;
      state_.mode = rig::BucketMode::kIdle;  // Complete() publishes the mode change with the completion
      state_.velocity = ArmVelocity{};
    }
    return Complete(c);
  }

  // RELATIVE / ABSOLUTE.
  if (!std::isfinite(c.dx_m) || !std::isfinite(c.dz_m) || !std::isfinite(c.dtheta_rad) ||
      !std::isfinite(c.duration_s)) {
    return Reject(c, "non-finite value in command");
  }
  if (state_.mode == rig::BucketMode::kHolding) {
    return Reject(c, "holding after fault (" + state_.reason + "): send CLEAR_FAULT");
  }
  if (busy()) return Reject(c, "busy: command " + std::to_string(state_.active_command_id) + " is executing");
  if (!(c.duration_s > 0.0)) return Reject(c, Fmt("duration %.4f s must be > 0", c.duration_s));
  if (c.duration_s > config_.max_duration_s) {
    return Reject(c, Fmt("duration %.3f s exceeds max %.3f s", c.duration_s, config_.max_duration_s));
  }
  const ArmPose start = traj_.current();
  const ArmPose target = c.kind == rig::CommandKind::kRelative
                             ? ArmPose{start.x_m + c.dx_m, start.z_m + c.dz_m, start.theta_rad + c.dtheta_rad}
                             : ArmPose{c.dx_m, c.dz_m, c.dtheta_rad};
  const Workspace& w = config_.workspace;
  if (!w.Contains(target)) {
    return Reject(c, Fmt("outside workspace: target (%.4f, %.4f, %.4f)", target.x_m, target.z_m, target.theta_rad) +
                         Fmt(" not in x [%.3f, %.3f] z [%.3f,", w.x_min_m, w.x_max_m, w.z_min_m) +
                         Fmt(" %.3f] theta [%.3f, %.3f]", w.z_max_m, w.theta_min_rad, w.theta_max_rad));
  }
  std::string why = traj_.Plan(start, target, c.duration_s);
  if (!why.empty()) return Reject(c, std::move(why));
  state_.active_command_id = c.command_id;
  state_.reason.clear();
  steps_since_state_ = 0;
  SetMode(rig::BucketMode::kMoving);
  return {SubmitOutcome::kAccepted, {}};
}

void ArmDriverCore::RequestStop(const std::string& reason) {
  if (state_.mode == rig::BucketMode::kMoving) BeginStop(reason, false);
}

void ArmDriverCore::BeginStop(const std::string& reason, bool fault) {
  if (fault) fault_stop_ = true;
  if (fault || state_.mode != rig::BucketMode::kStopping) state_.reason = reason;
  if (!busy()) {
    if (fault) SetMode(rig::BucketMode::kHolding);
    return;
  }
  traj_.BeginStop();
  SetMode(rig::BucketMode::kStopping);
  if (!traj_.Active() && !awaiting_) Finish();
}

bool ArmDriverCore::WantsSetpoint() const {
  return busy() && traj_.Active() && (!awaiting_ || feedback_stale_);
}

ArmSetpoint ArmDriverCore::NextSetpoint() {
  ArmSetpoint sp = traj_.Next();
  sp.seq = next_seq_++;
  sp.last = !traj_.Active();
  outstanding_ = sp;
  awaiting_ = true;
  missed_periods_ = 0;
  // Without feedback the stop runs open loop: done when the last setpoint is out.
  if (feedback_stale_ && !traj_.Active()) {
    awaiting_ = false;
    Finish();
  }
  return sp;
}

void ArmDriverCore::OnFeedback(const ArmFeedback& fb) {
  if (fb.seq == 0) {
    if (busy()) {
      BeginStop("backend reported a pose reset while moving", true);
      return;
    }
    const bool first = !ready_;
    ready_ = true;
    state_.pose = fb.pose;
    state_.stamp_ns = fb.stamp_ns;
    traj_.Hold(fb.pose);
    if (fb.fault && state_.mode == rig::BucketMode::kIdle) {
      // A real arm's fault at rest (an e-stop, a lost connection): hold until CLEAR_FAULT.
      state_.reason = "backend fault: " + (fb.reason.empty() ? std::string("(no reason given)") : fb.reason);
      SetMode(rig::BucketMode::kHolding);
      return;
    }
    if (first || state_.mode == rig::BucketMode::kIdle) Snapshot();
    return;
  }
  if (!awaiting_ || fb.seq != outstanding_.seq) {
    if (fb.fault && busy()) BeginStop("backend fault: " + fb.reason, true);
    return;
  }
  awaiting_ = false;
  missed_periods_ = 0;
  state_.pose = fb.pose;
  state_.stamp_ns = fb.stamp_ns;
  state_.velocity = outstanding_.velocity;
  if (fb.fault) {
    BeginStop("backend fault: " + (fb.reason.empty() ? std::string("(no reason given)") : fb.reason), true);
  } else {
    const double ex = std::abs(fb.pose.x_m - outstanding_.pose.x_m);
    const double ez = std::abs(fb.pose.z_m - outstanding_.pose.z_m);
    const double eth = std::abs(fb.pose.theta_rad - outstanding_.pose.theta_rad);
    if (!(ex <= config_.max_tracking_error_m) || !(ez <= config_.max_tracking_error_m) ||
        !(eth <= config_.max_tracking_error_rad)) {
      BeginStop(Fmt("tracking error (%.4f m, %.4f m, %.4f rad) above tolerance", ex, ez, eth), true);
    }
  }
  if (!busy()) return;
  if (!traj_.Active()) {
    Finish();
    return;
  }
  if (++steps_since_state_ >= config_.state_every_steps) {
    steps_since_state_ = 0;
    Snapshot();
  }
}

void ArmDriverCore::OnMissedPeriod() {
  if (!awaiting_ || feedback_stale_) return;
  if (++missed_periods_ <= config_.feedback_stale_periods) return;
  feedback_stale_ = true;
  awaiting_ = false;
  BeginStop("arm feedback stale: none for " + std::to_string(missed_periods_) + " servo periods (seq " +
                std::to_string(outstanding_.seq) + ")",
            true);
  if (busy() && !traj_.Active()) Finish();
}

void ArmDriverCore::Finish() {
  state_.velocity = ArmVelocity{};
  if (state_.mode == rig::BucketMode::kMoving) {
    state_.last_completed_command_id = state_.active_command_id;
    state_.active_command_id = 0;
    state_.reason.clear();
    SetMode(rig::BucketMode::kIdle);
    return;
  }
  // Stopping.
  state_.active_command_id = 0;
  if (stop_command_id_ != 0) {
    state_.last_completed_command_id = stop_command_id_;
    stop_command_id_ = 0;
  }
  if (fault_stop_) {
    SetMode(rig::BucketMode::kHolding);
  } else {
    SetMode(rig::BucketMode::kIdle);
  }
}

}  // namespace rockex::arm_driver
