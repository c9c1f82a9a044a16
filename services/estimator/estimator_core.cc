// The estimator's event logic: one GP-UKF step per completed bucket command.
#include "estimator/estimator_core.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gp/predictor.h"
#include "rig/features.h"
#include "ukf/angles.h"
#include "ukf/rock_measurement_model.h"

namespace rockex::estimator {
namespace {

rig::EstimateNote NoPoseNote(const PoseSelection& sel) {
  return sel.kind == PoseSelection::Kind::kTrackingLost ? rig::EstimateNote::kTrackingLost : rig::EstimateNote::kNoPose;
}

int64_t SecondsToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

template <class... Args>
std::string Fmt(const char* fmt, Args... args) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

void Validate(const EstimatorConfig& c) {
  if (!(c.initial_length_m > 0.0) || !std::isfinite(c.initial_length_m)) {
    throw std::invalid_argument("EstimatorConfig: initial_length_m must be > 0 and finite");
  }
  if (!(c.initial_length_variance > 0.0) || !std::isfinite(c.initial_length_variance)) {
    throw std::invalid_argument("EstimatorConfig: initial_length_variance must be > 0");
  }
  if (!(c.theta_b_variance > 0.0) || !std::isfinite(c.theta_b_variance)) {
    throw std::invalid_argument("EstimatorConfig: theta_b_variance must be > 0");
  }
  if (!(c.pose_tolerance_s >= 0.0) || !(c.pose_wait_s >= 0.0) || !(c.pose_buffer_s > 0.0) ||
      !(c.dl_extrapolation_m >= 0.0) || !std::isfinite(c.dl_extrapolation_m)) {
    throw std::invalid_argument(
        "EstimatorConfig: tolerances, waits and dl_extrapolation_m must be finite and >= 0 (the pose buffer > 0)");
  }
  for (const auto& limit : {c.limits.min_length_m, c.limits.max_length_m, c.limits.max_dl_m}) {
    if (limit && (!(*limit > 0.0) || !std::isfinite(*limit))) {
      throw std::invalid_argument("EstimatorConfig: a domain limit must be > 0 and finite");
    }
  }
  if (std::isnan(c.nis_gate)) throw std::invalid_argument("EstimatorConfig: nis_gate is NaN");
}

}  // namespace

std::optional<ModelDomain> ModelDomainOf(std::span<const double> lo, std::span<const double> hi,
                                         std::string& error) {
  if (lo.size() != gp::kInputDim || hi.size() != gp::kInputDim) {
    error = Fmt("model domain: %zu and %zu input ranges, not %d", lo.size(), hi.size(), gp::kInputDim);
    return std::nullopt;
  }
  const std::size_t l = ukf::kLambdaR, d = ukf::kXiCommandOffset + ukf::kDlB;
  for (std::size_t i : {l, d}) {
    if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]) || !(hi[i] >= lo[i])) {
      error = Fmt("model domain: %s range [%g, %g] is not finite and ordered", i == l ? "lambda_r" : "dL_b", lo[i],
                  hi[i]);
      return std::nullopt;
    }
  }
  if (!(lo[l] > 0.0) || !(hi[l] > lo[l])) {
    error = Fmt("model domain: lambda_r range [%g, %g] m is empty or not > 0 (no rock length to estimate)", lo[l],
                hi[l]);
    return std::nullopt;
  }
  if (!(hi[d] > 0.0)) {
    error = Fmt("model domain: largest dL_b %g m is not > 0", hi[d]);
    return std::nullopt;
  }
  return ModelDomain{lo[l], hi[l], hi[d]};
}

std::optional<ModelDomain> Narrowed(const ModelDomain& model, const DomainLimits& limits, std::string& error) {
  ModelDomain d = model;
  if (limits.min_length_m) d.min_length_m = std::max(d.min_length_m, *limits.min_length_m);
  if (limits.max_length_m) d.max_length_m = std::min(d.max_length_m, *limits.max_length_m);
  if (!(d.max_length_m > d.min_length_m)) {
    error = Fmt("the lambda_r limits narrow the model's range [%.4g, %.4g] m to nothing ([%.4g, %.4g] m)",
                model.min_length_m, model.max_length_m, d.min_length_m, d.max_length_m);
    return std::nullopt;
  }
  return d;
}

EstimatorCore::EstimatorCore(gp::BatchPredictor& predictor, EstimatorConfig config,
                             std::function<ModelIdentity()> identity)
    : predictor_(predictor),
      config_((Validate(config), std::move(config))),
      identity_(std::move(identity)),
      ukf_(predictor_, config_.ukf),
      bucket_angle_(ukf::BucketAngleMeasurementModel(config_.theta_b_variance)),
      poses_(SecondsToNs(config_.pose_buffer_s)) {
  std::string error;
  if (config_.model_domain && !SetModelDomain(*config_.model_domain, error)) {
    throw std::invalid_argument("EstimatorConfig: " + error);
  }
}

double EstimatorCore::max_step_through_model_m() const {
  if (!domain_) return 0.0;
  const double longest = domain_->max_dl_m + config_.dl_extrapolation_m;
  return config_.limits.max_dl_m ? std::min(longest, *config_.limits.max_dl_m) : longest;
}

bool EstimatorCore::SetModelDomain(const ModelDomain& model, std::string& error) {
  const std::optional<ModelDomain> d = Narrowed(model, config_.limits, error);
  if (!d) return false;
  ukf_.SetLengthRange(d->min_length_m, d->max_length_m);  // projects an initialised mean
  config_.ukf.transition.min_length_m = d->min_length_m;
  config_.ukf.transition.max_length_m = d->max_length_m;
  domain_ = d;
  return true;
}

void EstimatorCore::OnCommand(const rig::BucketCommand& command, int64_t now_ns) {
  if (!std::isfinite(command.dx_m) || !std::isfinite(command.dz_m) || !std::isfinite(command.dtheta_rad)) {
    ++rejected_samples_;
    return;
  }
  commands_[command.command_id] = command;
  while (commands_.size() > 64) commands_.erase(commands_.begin());
  if (pending_ && !pending_->command && pending_->command_id == command.command_id) {
    pending_->command = commands_[command.command_id];
    TryResolve(now_ns, false);
  }
}

std::optional<EstimatorCore::Pose> EstimatorCore::PoseAtOrBefore(int64_t t_ns) const {
  for (auto it = states_.rbegin(); it != states_.rend(); ++it) {
    if (it->stamp_ns <= t_ns) return Pose{it->x_m, it->z_m, it->theta_rad};
  }
  return std::nullopt;
}

void EstimatorCore::OnBucketState(const rig::BucketState& state, int64_t now_ns) {
  if (!std::isfinite(state.x_m) || !std::isfinite(state.z_m) || !std::isfinite(state.theta_rad)) {
    ++rejected_samples_;
    return;
  }
  states_.push_back(state);
  while (states_.size() > kStateHistory) states_.pop_front();
  if (!seen_bucket_) {
    seen_bucket_ = true;
    // The first state may report a step completed before we listened; it
    // is a step of ours only if we saw its command.
    if (commands_.count(state.last_completed_command_id) == 0) {
      last_completed_seen_ = state.last_completed_command_id;
      last_end_ = Pose{state.x_m, state.z_m, state.theta_rad};
      return;
    }
  }
  const uint64_t k = state.last_completed_command_id;
  if (k == 0 || k == last_completed_seen_) return;
  last_completed_seen_ = k;
  if (pending_) TryResolve(now_ns, true);  // a new step ended before the old one's pose came
  PendingStep step;
  step.command_id = k;
  auto it = commands_.find(k);
  if (it != commands_.end()) step.command = it->second;
  step.previous_end = last_end_;
  step.end = state;
  step.deadline_ns = now_ns + SecondsToNs(config_.pose_wait_s);
  pending_ = step;
  last_end_ = Pose{state.x_m, state.z_m, state.theta_rad};
  TryResolve(now_ns, false);
}

void EstimatorCore::OnRockPose(const rig::RockPose& pose, int64_t now_ns) {
  if (config_.body_id >= 0 && pose.body_id != config_.body_id) return;
  if (!std::isfinite(pose.x_m) || !std::isfinite(pose.z_m) || !std::isfinite(pose.theta_rad)) {
    ++rejected_samples_;
    return;
  }
  poses_.Add(pose);
  TryResolve(now_ns, false);
}

rig::EpisodeChange EstimatorCore::OnEpisodeEvent(const rig::EpisodeEvent& event, int64_t /*now_ns*/) {
  // rig/episode_tracker.h decides: only a BEGIN of a new episode restarts
  // the filter (not a repeat, not a BEGIN whose END came first).
  const rig::EpisodeChange change = episodes_.OnEvent(event);
  if (change != rig::EpisodeChange::kBegun) return change;
  initialized_ = false;
  pending_.reset();
  // The rig's first frame of the new episode (stamped at the reset, like the
  // BEGIN) may have arrived before the BEGIN did: it comes by another path
  // (mocap bridge). It is kept; everything older belongs to the last episode.
  if (event.stamp_ns > 0) {
    poses_.DropBefore(event.stamp_ns);
  } else {
    poses_.Clear();
  }
  step_ = 0;
  return change;
}

void EstimatorCore::Poll(int64_t now_ns) { TryResolve(now_ns, false); }

void EstimatorCore::Flush() { TryResolve(0, true); }

std::vector<rig::RockEstimate> EstimatorCore::TakeEstimates() {
  std::vector<rig::RockEstimate> out;
  out.swap(out_);
  return out;
}

void EstimatorCore::TryResolve(int64_t now_ns, bool force) {
  if (!pending_) return;
  const int64_t t_c = pending_->end.stamp_ns;
  // Both the step-end pose and the step's command (another writer's, so it
  // may come after the completion) are waited for, up to the deadline.
  const bool have_inputs = poses_.HasAtOrAfter(t_c) && pending_->command.has_value();
  if (!force && !have_inputs && now_ns < pending_->deadline_ns) return;
  PoseSelection sel = SelectStepEndPose(poses_, t_c, SecondsToNs(config_.pose_tolerance_s));
  if (sel.kind == PoseSelection::Kind::kNoPose && !poses_.HasAtOrAfter(t_c)) {
    sel.reason += Fmt(" (waited %.3f s)", config_.pose_wait_s);
  }
  const PendingStep step = *pending_;
  pending_.reset();
  Resolve(step, sel);
}

void EstimatorCore::Anchor(const ukf::RockMeasurement& z, double theta_b_rad, double length_m,
                           double length_variance) {
  ukf::RockState m;
  m << z(0), z(1), z(2), theta_b_rad, length_m;
  ukf::RockCovariance p = ukf::RockCovariance::Zero();
  p.diagonal() << config_.ukf.measurement_variance(0), config_.ukf.measurement_variance(1),
      config_.ukf.measurement_variance(2), config_.theta_b_variance, length_variance;
  ukf_.Initialize(m, p);
}

std::string EstimatorCore::ConditionThetaB(double theta_b_rad) {
  if (!std::isfinite(theta_b_rad)) return "bucket angle not finite: theta_b not conditioned on it";
  const ukf::FilterStatus st = ukf_.Update(bucket_angle_, Eigen::VectorXd::Constant(1, theta_b_rad));
  if (!st.ok()) return "bucket angle not fused: " + st.error;
  return "";
}

void EstimatorCore::Resolve(const PendingStep& step, const PoseSelection& sel) {
  const rig::BucketState& end = step.end;
  std::optional<ukf::RockMeasurement> z;
  int64_t stamp = end.stamp_ns;
  if (sel.pose) {
    z = ukf::RockMeasurement(sel.pose->x_m - end.x_m, sel.pose->z_m - end.z_m, ukf::WrapAngle(sel.pose->theta_rad));
    stamp = sel.pose->stamp_ns;
  }
  const Eigen::Vector3d no_innovation = Eigen::Vector3d::Zero();

  if (!initialized_) {
    if (!domain_) {
      Emit(step, rig::EstimateNote::kNotInitialised, stamp, false, true, no_innovation, 0.0,
           "not initialised: no model domain yet (ModelStatus)");
      return;
    }
    if (!z) {
      Emit(step, rig::EstimateNote::kNotInitialised, stamp, false, true, no_innovation, 0.0,
           "not initialised: " + sel.reason);
      return;
    }
    // The sync step after a reset can end before the arm driver has heard
    // of the reset: its completion state is the old scene's bucket (the
    // scoop's end, high above the soil) while the nearest frame is the new
    // rock. That pair is no pose of either scene; wait for a state of this
    // episode (the controller syncs again on a stale estimate).
    if (episodes_.has_episode() && !episodes_.InEpisode(end.stamp_ns)) {
      Emit(step, rig::EstimateNote::kBeforeBegin, stamp, false, true, no_innovation, 0.0,
           Fmt("not initialised: the bucket state that ended step %llu (rig %.3f s) predates the episode's BEGIN "
               "(%.3f s)",
               static_cast<unsigned long long>(step.command_id), end.stamp_ns * 1e-9, episodes_.begin_stamp_ns() * 1e-9));
      return;
    }
    Anchor(*z, end.theta_rad, std::clamp(config_.initial_length_m, domain_->min_length_m, domain_->max_length_m),
           config_.initial_length_variance);
    initialized_ = true;
    step_ = 0;
    Emit(step, rig::EstimateNote::kInitialised, stamp, true, false, no_innovation, 0.0,
         "initialised from the measurement");
    return;
  }
  ++step_;

  // The step's u = (phi, dL_b, dtheta_b). The start pose is the bucket's
  // at the command's issue on the rig clock (at rest between steps), from
  // the state history, so it does not depend on when the command arrived.
  std::optional<rig::BucketMotion> motion;
  std::optional<Pose> start = step.previous_end;
  if (step.command) {
    if (auto p = PoseAtOrBefore(step.command->issued_ns)) start = p;
  }
  if (step.command && step.command->kind == rig::CommandKind::kRelative) {
    const auto& c = *step.command;
    motion = rig::BucketMotion{c.dx_m, c.dz_m, c.dtheta_rad};
  } else if (start) {
    motion = rig::BucketMotion{end.x_m - start->x_m, end.z_m - start->z_m,
                               ukf::WrapAngle(end.theta_rad - start->theta_rad)};
  }
  const double length_m = ukf_.mean()(ukf::kLambdaR);
  const double length_var = ukf_.covariance()(ukf::kLambdaR, ukf::kLambdaR);
  if (!motion) {
    if (z) {
      Anchor(*z, end.theta_rad, length_m, length_var);
      Emit(step, rig::EstimateNote::kMotionUnknown, stamp, true, false, no_innovation, 0.0,
           "bucket motion unknown: re-anchored on the measurement");
    } else {
      Emit(step, rig::EstimateNote::kMotionUnknown, stamp, false, true, no_innovation, 0.0,
           "bucket motion unknown and " + sel.reason);
    }
    return;
  }
  const rig::BucketAction a = rig::ToAction(*motion);
  if (a.dL_b_m > max_step_through_model_m()) {
    if (z) {
      Anchor(*z, end.theta_rad, length_m, length_var);
      Emit(step, rig::EstimateNote::kOutsideDomain, stamp, true, false, no_innovation, 0.0,
           Fmt("move of %.3f m outside the model's domain: re-anchored on the measurement", a.dL_b_m));
    } else {
      ukf::RockState m = ukf_.mean();
      ukf::RockCovariance p = ukf_.covariance();
      m(ukf::kXrb) -= motion->dx_b_m;
      m(ukf::kZrb) -= motion->dz_b_m;
      m(ukf::kThetaB) = end.theta_rad;
      const double grow = 0.25 * a.dL_b_m * a.dL_b_m;
      p(ukf::kXrb, ukf::kXrb) += grow;
      p(ukf::kZrb, ukf::kZrb) += grow;
      ukf_.Initialize(m, p);
      Emit(step, rig::EstimateNote::kOutsideDomain, stamp, false, false, no_innovation, 0.0,
           Fmt("move of %.3f m outside the model's domain, ", a.dL_b_m) + sel.reason +
               ": shifted assuming the rock stayed");
    }
    return;
  }

  const ukf::Command u(a.phi_rad, a.dL_b_m, a.dtheta_b_rad);
  const ukf::GpUkfStepResult r = ukf_.Step(u, z);
  if (r.updated && config_.nis_gate > 0.0 && r.nis > config_.nis_gate) {
    Anchor(*z, end.theta_rad, length_m, length_var);
    Emit(step, rig::EstimateNote::kGated, stamp, true, false, r.innovation, r.nis,
         Fmt("innovation gated (NIS %.1f): re-anchored on the measurement, lambda_r kept", r.nis));
    return;
  }
  if (!r.predicted) {
    if (z) Anchor(*z, end.theta_rad, length_m, length_var);
    Emit(step, rig::EstimateNote::kPredictFailed, stamp, false, true, no_innovation, 0.0,
         "prediction failed: " + r.status.error);
    return;
  }
  const std::string angle = ConditionThetaB(end.theta_rad);
  const std::string angle_note = angle.empty() ? "" : "; " + angle;
  if (!r.status.ok()) {
    Emit(step, rig::EstimateNote::kUpdateFailed, stamp, false, false, no_innovation, 0.0,
         "update failed (predict only): " + r.status.error + angle_note);
    return;
  }
  if (!r.updated) {
    Emit(step, NoPoseNote(sel), stamp, false, false, no_innovation, 0.0, "predict only: " + sel.reason + angle_note);
    return;
  }
  Emit(step, rig::EstimateNote::kUpdated, stamp, true, false, r.innovation, r.nis, angle);
}

void EstimatorCore::Emit(const PendingStep& step, rig::EstimateNote note, int64_t stamp_ns, bool updated, bool stale,
                         const Eigen::Vector3d& innovation, double nis, std::string reason) {
  rig::RockEstimate e;
  e.stamp_ns = stamp_ns;
  e.step = step_;
  e.command_id = step.command_id;
  e.episode = episodes_.episode();
  if (ukf_.initialized()) {
    e.mean = ukf_.mean();
    e.covariance = ukf_.covariance();
  }
  e.innovation = innovation;
  e.nis = std::isfinite(nis) ? nis : 0.0;
  e.updated = updated;
  e.stale = stale;
  if (identity_) {
    const ModelIdentity id = identity_();
    e.model_server_id = id.server_id;
    e.model_version = id.version;
  }
  e.reason = std::move(reason);
  e.note = note;
  e.command_seen = step.command.has_value();
  out_.push_back(std::move(e));
}

}  // namespace rockex::estimator
