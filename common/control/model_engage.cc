// Model-based ENGAGE policy (argmin J each step).
#include "control/model_engage.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rig/features.h"

namespace rockex::control {

ModelEngagePolicy::ModelEngagePolicy(CaptureOptimizer& optimizer, ModelEngageConfig config)
    : config_(config), metric_(optimizer.config().metric), planner_(optimizer, config.lookahead) {
  if (!(config_.capture_radius_m > 0.0) || !(config_.lost_radius_m > config_.capture_radius_m) ||
      !(config_.step_duration_s > 0.0)) {
    throw std::invalid_argument("ModelEngagePolicy: need 0 < capture_radius < lost_radius and duration > 0");
  }
}

EngageOutcome ModelEngagePolicy::Step(const ControllerInputs& in, int) {
  EngageOutcome out;
  const double r_r = std::hypot(in.estimate(ukf::kXrb), in.estimate(ukf::kZrb));
  // Captured in the metric J minimises (the Euclidean r_R with the paper's).
  const double d_capture = CaptureDistance(in.estimate(ukf::kXrb), in.estimate(ukf::kZrb), metric_);
  char buf[128];
  if (d_capture < config_.capture_radius_m) {
    // The scoop is scripted and blind: it starts only on a measured rock,
    // not on one the filter coasts through lost tracking with.
    if (in.estimate_updated) {
      if (metric_.z_weight == 1.0) {
        std::snprintf(buf, sizeof buf, "captured: r_R %.4f m < r_S %.4f m", r_r, config_.capture_radius_m);
      } else {
        std::snprintf(buf, sizeof buf, "captured: r_R %.4f m, weighted %.4f m < r_S %.4f m", r_r, d_capture,
                      config_.capture_radius_m);
      }
      out.kind = EngageOutcome::Kind::kCaptured;
    } else {
      std::snprintf(buf, sizeof buf, "r_R %.4f m < r_S on a predict-only estimate: waiting for the rock pose", r_r);
      out.kind = EngageOutcome::Kind::kStop;
    }
    out.reason = buf;
    return out;
  }
  if (r_r > config_.lost_radius_m) {
    std::snprintf(buf, sizeof buf, "rock too far: r_R %.4f m > %.4f m", r_r, config_.lost_radius_m);
    out.kind = EngageOutcome::Kind::kFailed;
    out.reason = buf;
    return out;
  }
  LookaheadResult plan = planner_.Plan(in.estimate);
  OptimizeResult& opt = plan.step;
  if (!opt.ok) {
    out.kind = EngageOutcome::Kind::kStop;
    out.reason = "optimizer: " + opt.error;
    out.optimization = std::move(opt);
    return out;
  }
  const rig::BucketMotion m = rig::ToMotion({opt.u(ukf::kPhi), opt.u(ukf::kDlB), opt.u(ukf::kDthetaB)});
  out.kind = EngageOutcome::Kind::kMove;
  out.move = {MoveKind::kRelative, m.dx_b_m, m.dz_b_m, m.dtheta_b_rad, config_.step_duration_s};
  if (config_.lookahead.horizon == 1) {
    std::snprintf(buf, sizeof buf, "engage: argmin J = %.3g m^2", opt.cost);
  } else {
    // Which of the first moves won, its H-step cost against u*'s, and J.
    std::snprintf(buf, sizeof buf, "engage: look-ahead H %d chose %d of %d, V %.3g m^2 (u* %.3g), J %.3g m^2",
                  config_.lookahead.horizon, plan.chosen, plan.first_moves, plan.horizon_cost,
                  plan.one_step_horizon_cost, opt.cost);
  }
  out.reason = buf;
  out.optimization = std::move(opt);
  return out;
}

std::unique_ptr<StageMachine> MakeModelController(CaptureOptimizer& optimizer, StageMachineConfig config,
                                                  ModelEngageConfig engage) {
  return std::make_unique<StageMachine>(std::move(config), std::make_unique<ModelEngagePolicy>(optimizer, engage));
}

}  // namespace rockex::control
