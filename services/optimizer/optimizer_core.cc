// The optimizer's event logic: one decision per completed, estimated step.
#include "optimizer/optimizer_core.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rig/features.h"

namespace rockex::optimizer {
namespace {

using rig::BucketMode;
using rig::CommandKind;

std::string Fmt(const char* fmt, double a, double b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}
std::string Fmt(const char* fmt, double a) {
  char buf[160];
  std::snprintf(buf, sizeof buf, fmt, a);
  return buf;
}

}  // namespace

OptimizerCore::OptimizerCore(std::unique_ptr<control::CaptureController> controller, OptimizerCoreConfig config)
    : controller_(std::move(controller)), config_(config), next_id_(config.first_command_id) {
  if (!controller_) throw std::invalid_argument("OptimizerCore: null controller");
  if (!(config_.max_estimate_age_s > 0.0) || !(config_.max_bucket_silence_s > 0.0) ||
      !(config_.step_timeout_s > 0.0) || config_.first_command_id == 0) {
    throw std::invalid_argument("OptimizerCore: ages and timeouts must be > 0, first_command_id > 0");
  }
}

void OptimizerCore::StartEpisode(uint32_t episode, int64_t now_ns, int64_t begin_stamp_ns) {
  episodes_.Start(episode, begin_stamp_ns);
  Begin(now_ns);
}

void OptimizerCore::Begin(int64_t /*now_ns*/) {
  controller_->Reset();
  active_ = true;
  in_flight_ = 0;
  estimate_.reset();
  sync_pending_ = true;
  if (BucketOfThisScene()) IssueSync();
}

rig::EpisodeChange OptimizerCore::OnEpisodeEvent(const rig::EpisodeEvent& event, int64_t now_ns) {
  const rig::EpisodeChange change = episodes_.OnEvent(event);
  if (change == rig::EpisodeChange::kBegun) Begin(now_ns);
  // Otherwise only the END of the current episode acts: a repeat, a late
  // BEGIN, an END of another episode change nothing (rig/episode_tracker.h).
  if (change != rig::EpisodeChange::kEnded || !active_) return change;
  active_ = false;
  in_flight_ = 0;
  ControllerState r;
  r.stamp_ns = RigNow();
  r.episode = episode();
  r.stage = controller_->stage();
  r.reason = "episode ended by EpisodeEvent END";
  r.note = DecisionNote::kEpisodeEnd;
  reports_.push_back(r);
  return change;
}

void OptimizerCore::IssueSync() {
  sync_pending_ = false;
  control::BucketMove stop;
  stop.kind = control::MoveKind::kStop;
  const uint64_t id = Issue(CommandKind::kStop, stop);
  ControllerState r;
  r.stamp_ns = RigNow();
  r.episode = episode();
  r.stage = controller_->stage();
  r.command_id = id;
  r.reason = "episode start: sync step for a fresh estimate";
  r.note = DecisionNote::kSync;
  reports_.push_back(r);
}

void OptimizerCore::OnBucketState(const rig::BucketState& state, int64_t now_ns) {
  bucket_ = state;
  bucket_rx_ns_ = now_ns;
  if (in_flight_ != 0 && !completed_rx_ns_ && state.last_completed_command_id >= in_flight_) completed_rx_ns_ = now_ns;
  if (!active_) return;
  if (sync_pending_) {
    if (BucketOfThisScene()) IssueSync();
    return;
  }
  if (in_flight_ == 0) return;
  if (state.last_rejected_command_id == in_flight_ && state.last_completed_command_id < in_flight_) {
    Fail("command " + std::to_string(in_flight_) + " refused by the arm: " + state.reason);
    return;
  }
  if (state.mode == BucketMode::kHolding || state.mode == BucketMode::kFault) {
    Decide(now_ns, "");  // the stage machine fails on a bucket fault
    return;
  }
  TryDecide(now_ns);
}

void OptimizerCore::OnEstimate(const rig::RockEstimate& estimate, int64_t now_ns) {
  if (!active_ || in_flight_ == 0 || estimate.command_id != in_flight_) return;
  estimate_ = estimate;
  TryDecide(now_ns);
}

void OptimizerCore::Poll(int64_t now_ns) {
  if (!active_ || in_flight_ == 0) return;
  if (completed_rx_ns_) {
    // The estimator's time, from the completion: how long the arm (or a
    // simulator slowed by a busy machine) took to execute the step is not.
    if (static_cast<double>(now_ns - *completed_rx_ns_) * 1e-9 > config_.step_timeout_s) {
      Decide(now_ns, Fmt("no estimate for command %.0f within %.1f s of its completion",
                         static_cast<double>(in_flight_), config_.step_timeout_s));
    }
  } else if (static_cast<double>(now_ns - bucket_rx_ns_) * 1e-9 > config_.max_bucket_silence_s) {
    Decide(now_ns, "");  // the arm went silent mid-step: a STOP for a stale bucket state
  }
}

void OptimizerCore::TryDecide(int64_t now_ns) {
  if (!estimate_ || !bucket_ || bucket_->last_completed_command_id < in_flight_) return;
  Decide(now_ns, "");
}

void OptimizerCore::Decide(int64_t now_ns, const std::string& why_no_estimate) {
  control::ControllerInputs in;
  std::string note;
  DecisionNote why = why_no_estimate.empty() ? DecisionNote::kController : DecisionNote::kNoEstimate;
  if (estimate_ && why_no_estimate.empty()) {
    in.has_estimate = true;
    in.estimate = estimate_->mean;
    in.estimate_updated = estimate_->updated;
    in.estimate_stale = estimate_->stale;
    if (estimate_->stale) {
      note = "estimate stale: " + estimate_->reason;
      why = DecisionNote::kStaleEstimate;
    }
    if (bucket_) {
      const double age_s = static_cast<double>(bucket_->stamp_ns - estimate_->stamp_ns) * 1e-9;
      if (std::abs(age_s) > config_.max_estimate_age_s) {
        in.estimate_stale = true;
        note = Fmt("estimate %.3f s old on the rig clock (max %.3f s)", age_s, config_.max_estimate_age_s);
        why = DecisionNote::kStaleEstimate;
      }
    }
  } else {
    note = why_no_estimate;
  }
  if (bucket_) {
    in.has_bucket = true;
    in.bucket = {bucket_->x_m, bucket_->z_m, bucket_->theta_rad};
    const double silence_s = static_cast<double>(now_ns - bucket_rx_ns_) * 1e-9;
    const bool before_completion = bucket_->last_completed_command_id < in_flight_;
    in.bucket_stale = silence_s > config_.max_bucket_silence_s || before_completion;
    if (in.bucket_stale && why == DecisionNote::kController) why = DecisionNote::kBucketSilent;
    if (in.bucket_stale && note.empty()) {
      note = before_completion ? "bucket state predates the completion of command " + std::to_string(in_flight_)
                               : Fmt("no bucket state for %.1f s", silence_s);
    }
    in.bucket_fault = bucket_->mode == BucketMode::kHolding || bucket_->mode == BucketMode::kFault;
    if (in.bucket_fault) {
      note = "arm: " + bucket_->reason;
      why = DecisionNote::kArmFault;
    }
  }
  const control::Decision d = controller_->Next(in);
  estimate_.reset();
  in_flight_ = 0;

  uint64_t id = 0;
  switch (d.command.kind) {
    case control::MoveKind::kRelative: id = Issue(CommandKind::kRelative, d.command); break;
    case control::MoveKind::kAbsolute: id = Issue(CommandKind::kAbsolute, d.command); break;
    case control::MoveKind::kStop: id = Issue(CommandKind::kStop, d.command); break;
    case control::MoveKind::kNone: break;
  }
  ControllerState r;
  r.stamp_ns = RigNow();
  r.episode = episode();
  r.stage = d.stage;
  r.step = static_cast<uint32_t>(d.step);
  r.command_id = id;
  r.r_r_m = std::isfinite(d.r_r_m) ? d.r_r_m : 0.0;
  if (d.optimization) {
    const control::OptimizeResult& o = *d.optimization;
    r.phi_rad = o.u(ukf::kPhi);
    r.dl_m = o.u(ukf::kDlB);
    r.dtheta_rad = o.u(ukf::kDthetaB);
    r.predicted_mean = o.predicted_mean;
    r.predicted_variance = o.predicted_variance;
    r.cost = o.cost;
    r.round_trips = static_cast<uint32_t>(o.predict_calls);
  } else if (d.command.kind == control::MoveKind::kRelative) {
    const rig::BucketAction a = rig::ToAction({d.command.dx_m, d.command.dz_m, d.command.dtheta_rad});
    r.phi_rad = a.phi_rad;
    r.dl_m = a.dL_b_m;
    r.dtheta_rad = a.dtheta_b_rad;
  }
  r.reason = note.empty() ? d.reason : d.reason + " (" + note + ")";
  r.note = why;
  reports_.push_back(r);
  if (d.stage == control::Stage::kDone || d.stage == control::Stage::kFailed) active_ = false;
  if (!active_) in_flight_ = 0;
}

void OptimizerCore::Fail(const std::string& reason) {
  control::BucketMove stop;
  stop.kind = control::MoveKind::kStop;
  const uint64_t id = Issue(CommandKind::kStop, stop);
  ControllerState r;
  r.stamp_ns = RigNow();
  r.episode = episode();
  r.stage = control::Stage::kFailed;
  r.command_id = id;
  r.reason = reason;
  r.note = DecisionNote::kArmFault;
  reports_.push_back(r);
  active_ = false;
  in_flight_ = 0;
  estimate_.reset();
}

uint64_t OptimizerCore::Issue(CommandKind kind, const control::BucketMove& move) {
  rig::BucketCommand c;
  c.command_id = next_id_++;
  c.kind = kind;
  c.dx_m = move.dx_m;
  c.dz_m = move.dz_m;
  c.dtheta_rad = move.dtheta_rad;
  c.duration_s = kind == CommandKind::kStop ? 0.0 : move.duration_s;
  c.issued_ns = RigNow();
  commands_.push_back(c);
  in_flight_ = c.command_id;
  completed_rx_ns_.reset();
  estimate_.reset();
  return c.command_id;
}

std::vector<rig::BucketCommand> OptimizerCore::TakeCommands() {
  std::vector<rig::BucketCommand> out;
  out.swap(commands_);
  return out;
}

std::vector<ControllerState> OptimizerCore::TakeReports() {
  std::vector<ControllerState> out;
  out.swap(reports_);
  return out;
}

}  // namespace rockex::optimizer
