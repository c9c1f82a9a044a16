// A trial's record by rig stamps (rules in trial_record.h).
#include "campaign/trial_record.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rockex::campaign {
std::string TrialCounters::ToString() const {
  std::ostringstream o;
  o << "estimates=" << estimates << " no_pose=" << no_pose << " tracking_lost=" << tracking_lost
    << " gated=" << gated << " not_initialised=" << not_initialised << " predict_failed=" << predict_failed
    << " command_unseen=" << command_unseen << " syncs=" << syncs << " stale_stops=" << stale_stops
    << " timeout_stops=" << timeout_stops << " arm_faults=" << arm_faults << " truth_late=" << (truth_late ? 1 : 0)
    << " estimate_late=" << (estimate_late ? 1 : 0);
  return o.str();
}

bool TrialCounters::Anomalous() const {
  return no_pose > 0 || tracking_lost > 0 || not_initialised > 0 || predict_failed > 0 || command_unseen > 0 ||
         syncs != 1 || stale_stops > 0 || timeout_stops > 0 || arm_faults > 0 || truth_late || estimate_late;
}

TrialRecord::TrialRecord(uint32_t episode, double keep_every_s)
    : episode_(episode), keep_every_ns_(static_cast<int64_t>(std::llround(keep_every_s * 1e9))) {
  if (!(keep_every_s > 0.0) || !std::isfinite(keep_every_s)) {
    throw std::invalid_argument("TrialRecord: keep_every_s must be > 0");
  }
}

void TrialRecord::OnTruth(const rockex_GroundTruth& t) {
  if (t.episode != episode_) return;
  truth_.emplace(t.stamp_ns, t);
}

void TrialRecord::OnDecision(const rockex_ControllerState& d) {
  if (d.episode != episode_ || final_) return;
  decisions_.push_back(d);
  if (d.command_id > last_command_) last_command_ = d.command_id;
  switch (d.note) {
    case rockex_DECISION_SYNC: ++counters_.syncs; break;
    case rockex_DECISION_STALE_ESTIMATE: ++counters_.stale_stops; break;
    case rockex_DECISION_NO_ESTIMATE:
    case rockex_DECISION_BUCKET_SILENT: ++counters_.timeout_stops; break;
    case rockex_DECISION_ARM_FAULT: ++counters_.arm_faults; break;
    case rockex_DECISION_CONTROLLER:
    case rockex_DECISION_EPISODE_END: break;
  }
  if (d.stage == rockex_STAGE_DONE || d.stage == rockex_STAGE_FAILED) final_ = d;
}

void TrialRecord::OnEstimate(const rockex_RockEstimate& e) {
  // RockEstimate carries no episode, its command id does: the counters take
  // the estimates of this episode's commands once the decisions are in.
  estimates_.emplace(e.command_id,
                     EstimateInfo{e.mean[4], e.note, static_cast<bool>(e.command_seen), e.model_version});
}

TrialCounters TrialRecord::counters() const {
  TrialCounters c = counters_;
  for (const auto& d : decisions_) {
    if (d.command_id == 0) continue;
    auto it = estimates_.find(d.command_id);
    if (it == estimates_.end()) continue;
    const EstimateInfo& e = it->second;
    ++c.estimates;
    switch (e.note) {
      case rockex_ESTIMATE_NO_POSE: ++c.no_pose; break;
      case rockex_ESTIMATE_TRACKING_LOST: ++c.tracking_lost; break;
      case rockex_ESTIMATE_GATED: ++c.gated; break;
      case rockex_ESTIMATE_NOT_INITIALISED:
      case rockex_ESTIMATE_BEFORE_BEGIN: ++c.not_initialised; break;
      case rockex_ESTIMATE_PREDICT_FAILED: ++c.predict_failed; break;
      default: break;
    }
    if (!e.command_seen) ++c.command_unseen;
  }
  return c;
}

bool TrialRecord::complete() const {
  if (!final_) return false;
  return truth_.lower_bound(final_->stamp_ns) != truth_.end() &&
         (last_command_ == 0 || estimates_.count(last_command_) != 0);
}

void TrialRecord::GiveUp() {
  if (!final_) return;
  counters_.truth_late = truth_.lower_bound(final_->stamp_ns) == truth_.end();
  counters_.estimate_late = last_command_ != 0 && estimates_.count(last_command_) == 0;
}

bool TrialRecord::done() const { return final_ && final_->stage == rockex_STAGE_DONE; }

std::optional<rockex_GroundTruth> TrialRecord::final_truth() const {
  if (!final_) return std::nullopt;
  auto it = truth_.lower_bound(final_->stamp_ns);
  if (it != truth_.end()) return it->second;
  if (!truth_.empty()) return truth_.rbegin()->second;  // late: the newest there is (counted)
  return std::nullopt;
}

std::string TrialRecord::model_versions() const {
  uint32_t lo = std::numeric_limits<uint32_t>::max(), hi = 0;
  for (const auto& d : decisions_) {
    auto it = d.command_id != 0 ? estimates_.find(d.command_id) : estimates_.end();
    if (it == estimates_.end() || it->second.model_version == 0) continue;
    lo = std::min(lo, it->second.model_version);
    hi = std::max(hi, it->second.model_version);
  }
  if (hi == 0) return "";
  return lo == hi ? std::to_string(hi) : std::to_string(lo) + "-" + std::to_string(hi);
}

double TrialRecord::length_estimate_m() const {
  auto it = estimates_.find(last_command_);
  if (it != estimates_.end()) return it->second.length_m;
  // Late: the newest estimate of this episode's commands there is (counted).
  for (auto d = decisions_.rbegin(); d != decisions_.rend(); ++d) {
    if (auto e = estimates_.find(d->command_id); d->command_id != 0 && e != estimates_.end()) return e->second.length_m;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

rockex_ControllerStage TrialRecord::StageAt(int64_t stamp_ns) const {
  const rockex_ControllerState* best = nullptr;
  for (const auto& d : decisions_) {
    if (d.stamp_ns <= stamp_ns) best = &d;  // in issue order: a tie keeps the later
  }
  return best ? best->stage : rockex_STAGE_IDLE;
}

std::vector<TrajectoryPoint> TrialRecord::Trajectory() const {
  std::vector<TrajectoryPoint> out;
  if (truth_.empty()) return out;
  const int64_t t0 = truth_.begin()->first;
  const int64_t end = final_ ? final_->stamp_ns : std::numeric_limits<int64_t>::max();
  int64_t last_kept = 0;
  for (const auto& [stamp, t] : truth_) {
    if (stamp >= end) break;
    if (t.at_rest) continue;
    if (!out.empty() && stamp - last_kept < keep_every_ns_) continue;
    last_kept = stamp;
    out.push_back({static_cast<double>(stamp - t0) * 1e-9, StageAt(stamp), t});
  }
  if (const auto f = final_truth(); f && final_) {
    out.push_back({static_cast<double>(f->stamp_ns - t0) * 1e-9, StageAt(f->stamp_ns), *f});
  }
  return out;
}

}  // namespace rockex::campaign
