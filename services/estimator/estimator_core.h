// The estimator service's logic without DDS or clocks: rig events in, one
// RockEstimate per completed control step out (paper III.B, eq. 14-19).
//
// Event protocol (ARCHITECTURE.md "How they talk"):
//  - OnCommand(k): remembers command k.
//  - OnBucketState: kept in a short history. With a new
//    last_completed_command_id = k: step k ended at that state's stamp t_c.
//    The step is pending until a rock pose stamped >= t_c AND command k
//    have arrived (the command comes from another writer, so it may follow
//    the completion), or pose_wait_s of the caller's monotonic clock passed;
//    then the pose closest to t_c within +-pose_tolerance_s is the
//    measurement (pose_selector.h). The step's start pose is the newest
//    bucket state stamped at or before the command's issued_ns (the bucket
//    is at rest between steps), else the previous completion: rig stamps,
//    not arrival order, decide both.
//  - Resolving step k: u = (phi, dL_b, dtheta_b) from the command for
//    RELATIVE (phi = atan2(dz, dx), dL_b = hypot(dx, dz)); from the measured
//    bucket motion (end - start pose) for ABSOLUTE, STOP, CLEAR_FAULT or an
//    unseen command. z = [x_rock - x_bucket, z_rock - z_bucket, theta_rock]
//    with the bucket pose of the completion state (the same instant). One
//    GP-UKF Step (predict with u, update with z when there is one); then
//    theta_b is conditioned on the bucket's own angle: the filter's own
//    update with ukf::BucketAngleMeasurementModel(theta_b_variance), z =
//    theta_b of the completion state ("theta_b comes from the bucket"; the
//    Kalman step with H = e_3^T, lambda_r projected as after any update). A
//    non-finite angle or a failed update leaves the predicted/updated
//    estimate as it is and says so in the reason.
//  - No valid pose: predict only (updated = false, covariance grows).
//  - Predict failed (model server unreachable): the estimate is published
//    with stale = true and the reason, never as fresh; the position is
//    re-anchored on the measurement (lambda_r kept) so the next step starts
//    from where the rock is.
//  - An update with NIS > nis_gate is undone: re-anchor on the measurement
//    with lambda_r and its variance from before the step (the estimate
//    carries the rejected innovation and NIS, reason "innovation gated").
//  - A step with dL_b > the domain's max_dl_m + dl_extrapolation_m (capped
//    by limits.max_dl_m; a scripted approach or scoop move, far outside the
//    training range) does not go through the GP:
//    re-anchor on the measurement, or without one shift the position as if
//    the rock stayed (variance grown by (dL_b / 2)^2), updated = false.
//  - Not initialised yet: the first step with a measurement initialises
//    x = [z, theta_b, lambda0] with P = diag(R, theta_b_variance,
//    lambda0_variance) and publishes step 0, lambda0 = initial_length_m
//    clamped into the domain's lambda_r range; without a measurement a stale
//    "not initialised" estimate is published (so a waiting controller stops).
//  - SetModelDomain (the model's domain, ModelDomain below): where the GP
//    was trained, from ModelStatus (the service: the server it predicts
//    with) or the model file (offline, --local-model; config.model_domain),
//    narrowed by config.limits (explicit flags narrow, never widen: outside
//    its training range the GP reverts to its prior, so a wider range would
//    be a range the model cannot estimate on). Before the first one every
//    step is a stale "not initialised: no model domain" estimate: no range
//    is assumed for a model not yet seen. A later one (hot swap, failover to
//    a server with another model) applies from the next step: the lambda_r
//    mean is projected into the new range now (covariance kept). One whose
//    narrowed lambda_r range is empty is refused and the last one kept.
//  - A command, bucket state or rock pose with a non-finite number (network
//    input) is ignored and counted (rejected_samples()): a step's command is
//    then unseen, its completion comes with the next bucket state (they
//    repeat), a frame is one of many.
//  - OnEpisodeEvent: the episode rules of rig/episode_tracker.h. A BEGIN
//    that begins an episode there (not a repeat, not one whose END came
//    first): back to not initialised, poses stamped before the BEGIN and the
//    pending step dropped, step counter 0. A step whose completion state is
//    stamped before the current BEGIN does not initialise (kBeforeBegin).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimator/pose_selector.h"
#include "gp/predictor.h"
#include "rig/episode_tracker.h"
#include "rig/messages.h"
#include "rig/step_sampler.h"
#include "ukf/gp_ukf.h"

namespace rockex::estimator {

// The model's domain as the filter uses it, from the GP's training ranges.
struct ModelDomain {
  double min_length_m = 0.0;  // lambda_r (xi 4): GP-input clamp and mean projection (m), 0 < min < max
  double max_length_m = 0.0;
  // The longest step dL_b (xi 6) the GP was trained on (m), > 0. collect's
  // increments reach hypot(0.02, 0.01) = 0.022 m commanded, a little more
  // measured (the demo model: 0.0276 m); the controller's dL_max is 0.02 m,
  // a scripted approach or scoop move several times that (a 0.04 m move
  // once threw lambda_r from 0.15 to 0.48 m).
  double max_dl_m = 0.0;
  bool operator==(const ModelDomain&) const = default;
};

// The domain of GP input ranges in xi order (ModelStatus input_min/max,
// gp::LoadedModel input_min/max; 8 each). nullopt with `error` set when they
// give none the filter can use: a wrong size, a non-finite or inverted
// range of lambda_r or dL_b, lambda_r not > 0 or its range empty (a model of
// one rock length cannot estimate one), dL_b's maximum not > 0.
std::optional<ModelDomain> ModelDomainOf(std::span<const double> input_min, std::span<const double> input_max,
                                         std::string& error);

// Bounds given explicitly (--min-length-m, --max-length-m, --model-max-dl-m):
// each narrows what the model allows, never widens it.
struct DomainLimits {
  std::optional<double> min_length_m, max_length_m;  // lambda_r: max of the minima, min of the maxima
  std::optional<double> max_dl_m;  // caps the longest step through the GP (max_dl_m + dl_extrapolation_m)
};

// `model`'s lambda_r range narrowed by `limits`; nullopt with `error` when it
// becomes empty (min >= max).
std::optional<ModelDomain> Narrowed(const ModelDomain& model, const DomainLimits& limits, std::string& error);

struct EstimatorConfig {
  // ukf.transition.min/max_length_m are set from the domain (ModelDomain);
  // the values given here are not used.
  ukf::GpUkfConfig ukf;
  // The model's domain when known at construction (offline runs and
  // --local-model: the model file's); the service's comes by SetModelDomain.
  std::optional<ModelDomain> model_domain;
  DomainLimits limits;                     // explicit narrowing of every domain
  double initial_length_m = 0.15;          // lambda_r prior mean (m), > 0; clamped into the domain's range
  double initial_length_variance = 2.5e-3;  // lambda_r prior variance (m^2), > 0 (paper: a broad prior that converges)
  double theta_b_variance = 1e-6;          // bucket angle measurement variance (rad^2), > 0
  double pose_tolerance_s = rig::kStepPoseToleranceS;  // >= 0; see rig/step_sampler.h
  // Bounded wait for the step-end pose and the step's command (caller's
  // clock), >= 0. The rig's step-end frame always exists (rig_sim streams
  // one at every step end and repeats it while idle), so the wait runs out
  // only when the mocap or the optimizer is gone, or on a machine so loaded
  // that a process stalls this long: the estimate then says ESTIMATE_NO_POSE.
  double pose_wait_s = 2.0;
  double pose_buffer_s = 5.0;              // rig-clock window of buffered poses, > 0
  // Steps up to the model's longest trained dL_b plus this go through the
  // GP (m, >= 0 and finite). The trained longest is a sample maximum: a
  // model trained on steps up to 0.02 m has its longest just under it, the
  // controller's dL_max is 0.02 m exactly, and a GP's dL_b length scales (2-3
  // cm in our models) make 5 mm past the last sample a mild extrapolation,
  // while the scripted moves the bypass is for are several centimetres.
  double dl_extrapolation_m = 0.005;
  // Innovation gate: an update whose NIS exceeds this (chi2(3) 0.9999
  // quantile = 21.11) is a step the model cannot explain; it is not fused,
  // the position is re-anchored on the measurement and lambda_r kept. <= 0
  // disables the gate.
  double nis_gate = 21.11;
  int32_t body_id = -1;                    // RockPose body to track; -1: any
};

struct ModelIdentity {
  std::string server_id;
  uint32_t version = 0;
};

class EstimatorCore {
 public:
  // Keeps a reference to `predictor`. `identity` names the model behind the
  // last prediction (RemotePredictor's last server); may be empty. Throws
  // std::invalid_argument on an invalid config, also a model_domain that
  // its limits narrow to nothing.
  EstimatorCore(gp::BatchPredictor& predictor, EstimatorConfig config,
                std::function<ModelIdentity()> identity = {});

  // The model's domain (see the protocol above). Returns false with `error`
  // and changes nothing when config.limits narrow it to an empty range.
  bool SetModelDomain(const ModelDomain& model, std::string& error);
  // The domain the filter runs on (narrowed); nullopt before the first.
  const std::optional<ModelDomain>& domain() const { return domain_; }
  // Steps longer than this bypass the GP (m); 0 before the first domain.
  double max_step_through_model_m() const;

  // now_ns: the caller's monotonic clock (only bounds the pose wait).
  void OnCommand(const rig::BucketCommand& command, int64_t now_ns);
  void OnBucketState(const rig::BucketState& state, int64_t now_ns);
  void OnRockPose(const rig::RockPose& pose, int64_t now_ns);
  // What the event did (rig/episode_tracker.h); kBegun restarted the filter.
  rig::EpisodeChange OnEpisodeEvent(const rig::EpisodeEvent& event, int64_t now_ns);
  // Resolves a pending step whose pose wait has timed out.
  void Poll(int64_t now_ns);
  // Resolves a pending step now with the poses at hand (end of a recording).
  void Flush();

  // Estimates produced since the last call, oldest first.
  std::vector<rig::RockEstimate> TakeEstimates();

  bool initialized() const { return initialized_; }
  // Commands, bucket states and rock poses ignored for a non-finite number.
  uint64_t rejected_samples() const { return rejected_samples_; }
  bool step_pending() const { return pending_.has_value(); }
  uint64_t step() const { return step_; }
  uint32_t episode() const { return episodes_.episode(); }
  const rig::EpisodeCounts& episode_counts() const { return episodes_.counts(); }
  const EstimatorConfig& config() const { return config_; }

 private:
  struct Pose {
    double x_m = 0.0, z_m = 0.0, theta_rad = 0.0;
  };
  struct PendingStep {
    uint64_t command_id = 0;
    std::optional<rig::BucketCommand> command;
    std::optional<Pose> previous_end;  // the last completion before this one
    rig::BucketState end;
    int64_t deadline_ns = 0;
  };
  // Bucket states kept for the start pose of a step (PoseAtOrBefore): a
  // step's states, heartbeats and a reset's pose report, many times over.
  static constexpr std::size_t kStateHistory = 512;

  void TryResolve(int64_t now_ns, bool force);
  void Resolve(const PendingStep& step, const PoseSelection& selection);
  void Emit(const PendingStep& step, rig::EstimateNote note, int64_t stamp_ns, bool updated, bool stale,
            const Eigen::Vector3d& innovation, double nis, std::string reason);
  void Anchor(const ukf::RockMeasurement& z, double theta_b_rad, double length_m, double length_variance);
  // The bucket-angle update; "" when fused, else why not (for the reason).
  std::string ConditionThetaB(double theta_b_rad);
  // The newest bucket state stamped at or before t_ns (rig clock).
  std::optional<Pose> PoseAtOrBefore(int64_t t_ns) const;

  gp::BatchPredictor& predictor_;
  EstimatorConfig config_;
  std::function<ModelIdentity()> identity_;
  ukf::GpUkf ukf_;
  ukf::LinearMeasurementModel bucket_angle_;
  std::optional<ModelDomain> domain_;
  PoseBuffer poses_;
  std::map<uint64_t, rig::BucketCommand> commands_;
  rig::EpisodeTracker episodes_;
  std::deque<rig::BucketState> states_;
  std::optional<Pose> last_end_;
  uint64_t last_completed_seen_ = 0;
  bool seen_bucket_ = false;
  std::optional<PendingStep> pending_;
  bool initialized_ = false;
  uint64_t step_ = 0;
  uint64_t rejected_samples_ = 0;
  std::vector<rig::RockEstimate> out_;
};

}  // namespace rockex::estimator
