// The paper's ENGAGE stage (Fig. 3b, eq. 20-22): each step, move by the
// command minimising the predicted rock-to-bucket distance J; captured once
// r_R = hypot(x_rb, z_rb) < r_S (Fig. 3c), or, when the optimizer's
// CaptureMetric weights z_rb, once the distance in that metric is. With
// lookahead.horizon H > 1 the move is the first of the H-step sequence of
// least expected summed distance (lookahead.h); H = 1 is the paper's
// controller unchanged.
#pragma once

#include "control/lookahead.h"
#include "control/optimizer.h"
#include "control/stage_machine.h"

namespace rockex::control {

struct ModelEngageConfig {
  double capture_radius_m = 0.03;  // r_S: SCOOP once r_R < r_S
  double lost_radius_m = 0.30;     // FAILED ("rock too far") once r_R > this
  double step_duration_s = 1.0;    // dt of one u_b (paper: 1 s)
  LookaheadConfig lookahead;       // horizon 1: argmin J of the step alone
};

class ModelEngagePolicy final : public EngagePolicy {
 public:
  // Keeps a reference to `optimizer`. Throws std::invalid_argument unless
  // 0 < capture_radius_m < lost_radius_m and step_duration_s > 0, or on an
  // invalid lookahead config (LookaheadPlanner).
  ModelEngagePolicy(CaptureOptimizer& optimizer, ModelEngageConfig config);
  bool NeedsEstimate() const override { return true; }
  // u* = (phi, dL, dtheta) becomes the relative move (dL cos phi, dL sin phi, dtheta) (eq. 7).
  // A failed optimisation (model unreachable) is a kStop with the reason.
  // The reason says what the look-ahead chose when H > 1.
  EngageOutcome Step(const ControllerInputs& inputs, int engage_step) override;

 private:
  ModelEngageConfig config_;
  CaptureMetric metric_;  // the optimizer's: the capture test measures what J minimises
  LookaheadPlanner planner_;
};

// The paper's controller: StageMachine with ModelEngagePolicy.
std::unique_ptr<StageMachine> MakeModelController(CaptureOptimizer& optimizer, StageMachineConfig config,
                                                  ModelEngageConfig engage = {});

}  // namespace rockex::control
