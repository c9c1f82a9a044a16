// The per-step optimal command of the capture controller (eq. 20):
//   u* = argmin_u J(u | x^)  s.t.  phi_min <= phi <= phi_max,
//        0 <= dL_b <= dL_max,  dtheta_min <= dtheta_b <= dtheta_max,
// with J from cost.h. Designed for few model round trips (each Predict may be
// a DDS request to model_server):
//   1. ONE batched Predict (mean and variance, no gradients) over a fixed
//      candidate set:
//      16 directions at dL_max (the Fig. 7 observation: the optimum is mostly
//      at dL_max) plus a Halton (bases 2, 3, 5) set filling the box; the zero
//      move is always included.
//   2. The `refine_starts` best candidates, at least `start_separation` apart
//      (box-normalised units) so they come from different basins, get their
//      input gradients in ONE small Predict (gradients cost a second
//      triangular solve per point: asking them for all candidates would
//      double the step's largest batch), and are refined
//      together by a bound-constrained trust-region method. Each start's
//      model is q(d) = g d + 1/2 d^T (H_GN + M) d with g = dJ/du (exact, from
//      the GP input gradients), H_GN = 2 (g_s^T g_s + A^T A) the Gauss-Newton
//      Hessian of J written as a sum of squares (s = sqrt(Var dx + Var dz),
//      A = d[x_rb + E dx, z_rb + E dz]/du), and M an SR1 secant correction for
//      the curvature GN misses (large residuals). NLopt LD_SLSQP minimises q
//      within the bounds and a box trust region at 6 radii (2, 1, 1/2 ... 1/16
//      times the current one): no model calls. All starts' trial points go to
//      the model in ONE batched Predict per round (4 starts x 6 = 24 rows); each
//      start moves to its best trial if it lowers J, and its radius follows.
//   3. The result is the best point ever evaluated, so it is never worse than
//      the best candidate.
// Predict calls per Optimize <= max_predict_calls (default 5: screening,
// starts' gradients, 3 rounds).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "control/cost.h"
#include "gp/predictor.h"

namespace rockex::control {

// phi defaults to forward motions, [-pi/2, pi/2]: what `rockex collect` (and
// the paper's data collection) trains the model on; a command outside the
// training commands asks the GP to extrapolate, and an argmin over an
// extrapolating model picks whatever it gets wrong.
struct CommandBounds {
  double phi_min_rad = -std::numbers::pi / 2;  // direction of motion, atan2(dz_b, dx_b)
  double phi_max_rad = std::numbers::pi / 2;
  double dl_max_m = 0.02;                  // dl_min_m <= dL_b <= dl_max_m (paper: 0.02 m)
  // Paper: 0. Above 0 the bucket always advances: where every forward move
  // is uncertain and the GP gives the still bucket a small drift of the rock
  // toward it, argmin J with dL_b >= 0 can be the zero move step after step
  // (a stall at r_R just outside r_S until the step limit).
  double dl_min_m = 0.0;
  double dtheta_min_rad = -0.05;           // bucket rotation per step
  double dtheta_max_rad = 0.05;
};

// Where the model was trained, for the state part of xi = [x_rb, z_rb,
// theta_r, theta_b, lambda_r, ...]. A GP far outside its training inputs
// predicts its prior for every command, which makes J flat and the argmin
// arbitrary (a rotation at its bound, step after step, walked theta_b out of
// range in closed loop). So Optimize queries the model at the estimate
// clamped into [state_min, state_max] (J itself uses the true x_rb, z_rb),
// and narrows the dtheta_b bounds so that theta_b + dtheta_b stays inside
// [state_min(3), state_max(3)]; from outside, only rotations back toward
// the range are allowed. Unbounded (+-inf) by default; e.g. the training
// ranges of the model file (gp::LoadedModel::input_min/max).
struct StateDomain {
  RockState min = RockState::Constant(-std::numeric_limits<double>::infinity());
  RockState max = RockState::Constant(std::numeric_limits<double>::infinity());
};

struct OptimizerConfig {
  CommandBounds bounds;
  StateDomain domain;
  CaptureMetric metric;          // J's distance (cost.h); default: the paper's
  int candidate_count = 128;     // >= 17 (16 directions + zero move), points in the batched first call
  int refine_starts = 4;         // >= 0; 0 = candidates only
  int max_predict_calls = 5;     // >= 1, per Optimize
  double start_separation = 0.15;     // min distance between starts, in box-normalised units
  double initial_trust_radius = 0.25;  // box-normalised units
  double min_trust_radius = 1e-6;      // a start stops below this
};

// The dtheta_b range of a step from a bucket at theta_b (see StateDomain):
// [bounds.dtheta_min, bounds.dtheta_max] intersected with the rotations that
// keep theta_b + dtheta_b inside [domain.min(3), domain.max(3)]; when the two
// do not meet, the bound nearest to the domain (both ends equal). Returns
// {lower, upper} (rad), lower <= upper.
std::pair<double, double> DthetaRange(const CommandBounds& bounds, const StateDomain& domain, double theta_b_rad);

// One evaluated command: u = [phi (rad), dL_b (m), dtheta_b (rad)], its J (m^2)
// and the model's prediction [dx_rb, dz_rb, dtheta_r] at it.
struct ScoredCommand {
  Command u = Command::Zero();
  double cost = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
};

// What an Optimize evaluated besides its answer, for a caller that searches
// further (lookahead.h); each list sorted by cost, ascending.
struct OptimizeAlternatives {
  std::vector<ScoredCommand> local_minima;  // each refinement start's final point (one per basin)
  std::vector<ScoredCommand> screened;      // every candidate of step 1
};

struct OptimizeResult {
  bool ok = false;
  std::string error;          // when !ok: the predictor's reason
  Command u = Command::Zero();  // [phi (rad), dL_b (m), dtheta_b (rad)]
  double cost = 0.0;          // J(u) (m^2)
  Eigen::Vector3d predicted_mean = Eigen::Vector3d::Zero();      // E[dx_rb, dz_rb, dtheta_r] at u
  Eigen::Vector3d predicted_variance = Eigen::Vector3d::Zero();
  double best_candidate_cost = 0.0;  // J of the best candidate of step 1 (before refinement)
  int predict_calls = 0;      // BatchPredictor::Predict calls made by this Optimize
  int evaluations = 0;        // model points evaluated (rows over all calls)
};

class CaptureOptimizer {
 public:
  // Keeps a reference to `predictor`. Throws std::invalid_argument on an
  // invalid config (empty or inverted bounds, dl_max_m <= 0, counts out of range).
  CaptureOptimizer(gp::BatchPredictor& predictor, OptimizerConfig config);

  // Throws std::invalid_argument on a non-finite x_hat. A failed Predict is
  // returned as ok = false with the reason (no command). See StateDomain for
  // how x_hat outside the model's domain is handled.
  // With `alternatives` non-null it is filled too; the result is the same
  // either way.
  OptimizeResult Optimize(const RockState& x_hat, OptimizeAlternatives* alternatives = nullptr);

  // Candidate commands of step 1 (candidate_count x 3, one u per row).
  const Eigen::MatrixXd& candidates() const { return candidates_; }
  const OptimizerConfig& config() const { return config_; }
  // Replaces the state domain (e.g. when the model server swaps models).
  // Throws std::invalid_argument on NaN or min > max.
  void set_domain(const StateDomain& domain);
  long total_predict_calls() const { return total_predict_calls_; }
  // The model every Optimize asks (for a caller that must ask the same one).
  gp::BatchPredictor& predictor() const { return predictor_; }

 private:
  gp::BatchPredictor& predictor_;
  OptimizerConfig config_;
  Eigen::Vector3d lower_, upper_;
  Eigen::MatrixXd candidates_;
  long total_predict_calls_ = 0;
};

}  // namespace rockex::control
