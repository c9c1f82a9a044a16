// The scripted baseline of the paper's Fig. 1: no model. Approach as the
// paper's controller does, push forward horizontally by a fixed distance in
// equal steps, then the same scoop. Behind the same CaptureController
// interface so campaigns compare like with like.
#pragma once

#include <memory>

#include "control/stage_machine.h"

namespace rockex::control {

struct ScriptedBaselineConfig {
  double push_distance_m = 0.10;  // total horizontal push (+x, forward)
  double push_step_m = 0.02;      // per step (= dL_max of the paper's controller)
  double step_duration_s = 1.0;
};

class PushEngagePolicy final : public EngagePolicy {
 public:
  // Throws std::invalid_argument unless push_distance_m >= 0, push_step_m > 0, step_duration_s > 0.
  explicit PushEngagePolicy(ScriptedBaselineConfig config);
  bool NeedsEstimate() const override { return false; }
  // Step k < ceil(distance / step): move (+min(step, remaining), 0, 0); then kCaptured.
  EngageOutcome Step(const ControllerInputs& inputs, int engage_step) override;

 private:
  ScriptedBaselineConfig config_;
};

std::unique_ptr<StageMachine> MakeScriptedBaseline(StageMachineConfig config, ScriptedBaselineConfig baseline = {});

}  // namespace rockex::control
