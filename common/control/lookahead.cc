// Receding-horizon search over command sequences, one batched Predict per later step.
#include "control/lookahead.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rig/features.h"

namespace rockex::control {

namespace {

Command Canonical(const Command& u) {
  const rig::BucketAction a = rig::CanonicalAction({u(ukf::kPhi), u(ukf::kDlB), u(ukf::kDthetaB)});
  return Command(a.phi_rad, a.dL_b_m, a.dtheta_b_rad);
}

// The first moves (step 2 of the header): u*, then the alternatives in
// order, each predicted to leave the rock at least `separation_m` from where
// every move taken leaves it.
std::vector<ScoredCommand> FirstMoves(const RockState& x, const OptimizeResult& best, const OptimizeAlternatives& alt,
                                      double separation_m, int count) {
  auto lands = [&](const ScoredCommand& c) {
    return Eigen::Vector2d(x(ukf::kXrb) + c.mean(0), x(ukf::kZrb) + c.mean(1));
  };
  std::vector<ScoredCommand> taken = {{best.u, best.cost, best.predicted_mean, best.predicted_variance}};
  auto offer = [&](const ScoredCommand& c) {
    if (static_cast<int>(taken.size()) >= count) return;
    for (const ScoredCommand& t : taken) {
      if (!((lands(c) - lands(t)).norm() >= separation_m)) return;
    }
    taken.push_back({Canonical(c.u), c.cost, c.mean, c.variance});
  };
  for (const ScoredCommand& c : alt.local_minima) offer(c);
  for (const ScoredCommand& c : alt.screened) offer(c);
  return taken;
}

}  // namespace

LookaheadPlanner::LookaheadPlanner(CaptureOptimizer& optimizer, LookaheadConfig config)
    : optimizer_(optimizer), config_(config), rollout_(optimizer.predictor(), config.sigma, optimizer.config().metric) {
  if (config_.horizon < 1 || config_.first_moves < 1 || config_.continuation_directions < 1 ||
      !(config_.first_move_separation_m > 0.0) || !std::isfinite(config_.first_move_separation_m)) {
    throw std::invalid_argument(
        "LookaheadPlanner: need horizon >= 1, first_moves >= 1, continuation_directions >= 1 and a finite "
        "first_move_separation_m > 0");
  }
}

int LookaheadPlanner::max_predict_calls() const {
  return optimizer_.config().max_predict_calls + (config_.horizon - 1);
}

std::vector<Command> LookaheadPlanner::Continuations(const RockBelief& belief, const Command& previous) const {
  const CommandBounds& b = optimizer_.config().bounds;
  const auto [lo, hi] = DthetaRange(b, optimizer_.config().domain, belief.mean(ukf::kThetaB));
  const double still = std::clamp(0.0, lo, hi);
  std::vector<Command> c;
  c.reserve(static_cast<std::size_t>(config_.continuation_directions) + 2);
  c.push_back(Command(previous(ukf::kPhi), previous(ukf::kDlB), std::clamp(previous(ukf::kDthetaB), lo, hi)));
  const int n = config_.continuation_directions;
  for (int i = 0; i < n; ++i) {
    c.push_back(Command(b.phi_min_rad + (b.phi_max_rad - b.phi_min_rad) * (i + 0.5) / n, b.dl_max_m, still));
  }
  c.push_back(Command(std::clamp(0.0, b.phi_min_rad, b.phi_max_rad), b.dl_min_m, still));
  for (Command& u : c) u = Canonical(u);
  return c;
}

LookaheadResult LookaheadPlanner::Plan(const RockState& x_hat) {
  if (!x_hat.allFinite()) throw std::invalid_argument("LookaheadPlanner::Plan: non-finite estimate");
  LookaheadResult result;
  if (config_.horizon == 1) {
    result.step = optimizer_.Optimize(x_hat);
    if (result.step.ok) {
      result.sequence = {result.step.u};
      result.expected_distance_sq = {result.step.cost};
      result.horizon_cost = result.one_step_horizon_cost = result.step.cost;
    }
    return result;
  }

  OptimizeAlternatives alt;
  result.step = optimizer_.Optimize(x_hat, &alt);
  if (!result.step.ok) return result;
  const OptimizerConfig& oc = optimizer_.config();
  const std::vector<ScoredCommand> first =
      FirstMoves(x_hat, result.step, alt, config_.first_move_separation_m, config_.first_moves);
  const std::size_t k_moves = first.size();
  result.first_moves = static_cast<int>(k_moves);

  // One sequence per first move: its belief, moves and expected distances.
  std::vector<RockBelief> belief(k_moves);
  std::vector<std::vector<Command>> moves(k_moves);
  std::vector<std::vector<double>> distance(k_moves);
  for (std::size_t s = 0; s < k_moves; ++s) {
    const BeliefStep one = GpRollout::FromPrediction(x_hat, first[s].u, first[s].mean, first[s].variance,
                                                       optimizer_.config().metric);
    belief[s] = one.next;
    moves[s] = {first[s].u};
    distance[s] = {one.expected_distance_sq};
  }

  std::vector<RockBelief> pair_belief;
  std::vector<Command> pair_move;
  std::vector<std::size_t> pair_first(k_moves + 1);
  std::vector<BeliefStep> stepped;
  for (int k = 2; k <= config_.horizon; ++k) {
    pair_belief.clear();
    pair_move.clear();
    for (std::size_t s = 0; s < k_moves; ++s) {
      pair_first[s] = pair_move.size();
      for (const Command& u : Continuations(belief[s], moves[s].back())) {
        pair_belief.push_back(belief[s]);
        pair_move.push_back(u);
      }
    }
    pair_first[k_moves] = pair_move.size();
    const long rows_before = rollout_.rows();
    const gp::PredictStatus st = rollout_.Step(pair_belief, pair_move, oc.domain, stepped);
    ++result.step.predict_calls;
    result.step.evaluations += static_cast<int>(rollout_.rows() - rows_before);
    if (!st.ok) {
      result.step.ok = false;
      result.step.error = "look-ahead step " + std::to_string(k) + ": " + st.error;
      return result;
    }
    for (std::size_t s = 0; s < k_moves; ++s) {
      std::size_t best = pair_first[s];
      for (std::size_t p = pair_first[s] + 1; p < pair_first[s + 1]; ++p) {
        if (stepped[p].expected_distance_sq < stepped[best].expected_distance_sq) best = p;
      }
      belief[s] = stepped[best].next;
      moves[s].push_back(pair_move[best]);
      distance[s].push_back(stepped[best].expected_distance_sq);
    }
  }

  std::vector<double> total(k_moves, 0.0);
  for (std::size_t s = 0; s < k_moves; ++s) {
    for (double d : distance[s]) total[s] += d;
  }
  std::size_t chosen = 0;
  for (std::size_t s = 1; s < k_moves; ++s) {
    if (total[s] < total[chosen]) chosen = s;
  }
  result.chosen = static_cast<int>(chosen);
  result.sequence = moves[chosen];
  result.expected_distance_sq = distance[chosen];
  result.horizon_cost = total[chosen];
  result.one_step_horizon_cost = total[0];
  result.step.u = first[chosen].u;
  result.step.cost = first[chosen].cost;
  result.step.predicted_mean = first[chosen].mean;
  result.step.predicted_variance = first[chosen].variance;
  return result;
}

}  // namespace rockex::control
