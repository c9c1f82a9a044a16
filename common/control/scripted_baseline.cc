// Fixed-trajectory baseline (Fig. 1): approach, push, scoop.
#include "control/scripted_baseline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::control {

PushEngagePolicy::PushEngagePolicy(ScriptedBaselineConfig config) : config_(config) {
  if (!(config_.push_distance_m >= 0.0) || !(config_.push_step_m > 0.0) || !(config_.step_duration_s > 0.0) ||
      !std::isfinite(config_.push_distance_m)) {
    throw std::invalid_argument("PushEngagePolicy: invalid push distance, step or duration");
  }
}

EngageOutcome PushEngagePolicy::Step(const ControllerInputs&, int engage_step) {
  EngageOutcome out;
  const double done_m = engage_step * config_.push_step_m;
  const double remaining_m = config_.push_distance_m - done_m;
  if (remaining_m <= 1e-12) {
    out.kind = EngageOutcome::Kind::kCaptured;
    out.reason = "push complete";
    return out;
  }
  out.kind = EngageOutcome::Kind::kMove;
  out.move = {MoveKind::kRelative, std::min(config_.push_step_m, remaining_m), 0.0, 0.0, config_.step_duration_s};
  out.reason = "push " + std::to_string(engage_step + 1);
  return out;
}

std::unique_ptr<StageMachine> MakeScriptedBaseline(StageMachineConfig config, ScriptedBaselineConfig baseline) {
  return std::make_unique<StageMachine>(std::move(config), std::make_unique<PushEngagePolicy>(baseline));
}

}  // namespace rockex::control
