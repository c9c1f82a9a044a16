// The receding-horizon capture controller (issue 16, "look ahead"): the
// command sequence u_1..u_H of least expected summed squared rock-to-bucket
// distance over H steps; its first move is applied, and the next step plans
// again from the new estimate.
//
//   V(u_1..u_H | x^) = sum_{k=1..H} E[x_rb,k^2 + z_rb,k^2]
//                    = sum_{k=1..H} (E x_rb,k)^2 + (E z_rb,k)^2 + Var x_rb,k + Var z_rb,k   (m^2)
// with the beliefs rolled forward through the GP by the unscented transform
// (gp_rollout.h). The k = 1 term is J(u_1 | x^) of eq. 21-22 (x^ taken as
// exact, as the one-step controller does), so H = 1 is the paper's controller.
//
// Search, per Plan:
//   H = 1: CaptureOptimizer::Optimize, nothing else: the same command, cost
//          and Predict calls, bit for bit.
//   H > 1:
//   1. CaptureOptimizer::Optimize(x^) as for H = 1 (the one-step argmin u*,
//      <= max_predict_calls Predict calls, 5 by default), keeping what it
//      evaluated.
//   2. K = first_moves first moves: u*, then the refinement starts' local
//      minima, then the screened candidates, each in order of J, each taken
//      only if it is predicted to leave the rock at least
//      first_move_separation_m from where every move already taken leaves
//      it (E[x_rb, z_rb] after the step). Moves that lead to the same place
//      would be continued alike (a distance between commands would let
//      variants that differ only in dtheta_b fill the list); what is left
//      are good one-step moves to different places, where one that is
//      worse now may be better two steps on. Their beliefs after step 1
//      come from the predictions step 1 already made: no model call.
//   3. Each later step k = 2..H: every sequence is continued by the same C
//      moves: its own previous move again, `continuation_directions`
//      directions at dL_max spread over [phi_min, phi_max] (as the
//      optimizer's candidates), and the dL_min move (the zero move by
//      default), each dtheta_b = its previous move's (the directions and the
//      dL_min move: 0) kept within DthetaRange at the sequence's theta_b.
//      All K x C (belief, move) pairs with all their sigma points go to the
//      model in ONE Predict (K C 7 rows). Each sequence keeps the
//      continuation of least expected distance at step k (the one-step
//      controller in expectation, run from the sequence's belief: a rollout
//      of the base policy), adds that to its V, and moves on. The tree is
//      not branched further: K C pairs at every step, not K C^(k-1) at step k.
//   4. The first move of the sequence of least V; a tie goes to the lower
//      index, so to u* (the one-step answer).
// Predict calls per Plan <= max_predict_calls + (H - 1) (5 + H - 1 with the
// defaults: 6 at H = 2, 7 at H = 3); rows <= those of Optimize +
// (H - 1) K C 7 (168 per later step with the defaults K = 4, C = 6).
#pragma once

#include <string>
#include <vector>

#include "control/gp_rollout.h"
#include "control/optimizer.h"

namespace rockex::control {

struct LookaheadConfig {
  int horizon = 1;                  // H >= 1; 1 = the paper's one-step argmin J
  int first_moves = 4;              // K >= 1: first moves continued (H > 1)
  int continuation_directions = 4;  // >= 1: directions at dL_max among the C = directions + 2 continuations
  double first_move_separation_m = 0.005;  // > 0: between the predicted rock positions of two first moves
  ukf::SigmaPointParams sigma;      // for the belief propagation (gp_rollout.h)
};

struct LookaheadResult {
  // The move to apply, as the one-step controller reports it: u, J(u)
  // (eq. 21-22, the k = 1 term) and the prediction at u; ok and error are
  // the whole Plan's, predict_calls and evaluations count every model call
  // and row of the Plan.
  OptimizeResult step;
  std::vector<Command> sequence;                 // the chosen u_1..u_H (u_1 = step.u)
  std::vector<double> expected_distance_sq;      // E[x_rb,k^2 + z_rb,k^2] along it (m^2), k = 1..H
  double horizon_cost = 0.0;                     // V of the chosen sequence (m^2)
  double one_step_horizon_cost = 0.0;            // V of the sequence starting with u* (m^2)
  int chosen = 0;                                // index of the chosen first move; 0 = u*
  int first_moves = 1;                           // first moves compared
};

class LookaheadPlanner {
 public:
  // Keeps a reference to `optimizer`; asks the optimizer's predictor, within
  // the optimizer's bounds and current domain. Throws std::invalid_argument
  // on horizon < 1, first_moves < 1, continuation_directions < 1,
  // first_move_separation_m not > 0 or sigma parameters out of range.
  LookaheadPlanner(CaptureOptimizer& optimizer, LookaheadConfig config);

  // Throws std::invalid_argument on a non-finite x_hat. A failed Predict (or
  // a propagated covariance that is not positive definite) is returned as
  // step.ok = false with the reason and the step k it failed at; no command.
  LookaheadResult Plan(const RockState& x_hat);

  const LookaheadConfig& config() const { return config_; }
  // The most Predict calls one Plan makes (the bound above).
  int max_predict_calls() const;
  // The continuation moves C from a belief whose previous move was `previous`.
  std::vector<Command> Continuations(const RockBelief& belief, const Command& previous) const;

 private:
  CaptureOptimizer& optimizer_;
  LookaheadConfig config_;
  GpRollout rollout_;
};

}  // namespace rockex::control
