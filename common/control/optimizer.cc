// Batched multi-start Gauss-Newton trust-region minimisation of the capture cost.
#include "control/optimizer.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <nlopt.hpp>
#include <stdexcept>
#include <tuple>
#include <vector>

#include "rig/features.h"

namespace rockex::control {

namespace {

double Halton(int index, int base) {
  double f = 1.0, r = 0.0;
  for (int i = index; i > 0; i /= base) {
    f /= base;
    r += f * (i % base);
  }
  return r;
}

// One evaluated point, with what the local model needs.
struct Point {
  Command u = Command::Zero();
  double cost = std::numeric_limits<double>::infinity();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d variance = Eigen::Vector3d::Zero();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // dJ/du
  Eigen::Matrix3d gauss_newton = Eigen::Matrix3d::Zero();  // 2 (g_s^T g_s + A^T A)
};

struct Start {
  Point at;
  double radius = 0.0;  // trust radius, box-normalised
  bool active = true;
  Eigen::Matrix3d correction = Eigen::Matrix3d::Zero();  // SR1 secant correction of the GN Hessian
  int first_trial = 0;  // row of its first trial in the round's batch
};

// Quadratic model q(d) = g d + 1/2 d^T H d, for NLopt.
struct Quadratic {
  Eigen::Vector3d g;
  Eigen::Matrix3d h;
  static double Eval(unsigned, const double* d, double* grad, void* data) {
    const Quadratic* q = static_cast<const Quadratic*>(data);
    const Eigen::Map<const Eigen::Vector3d> dv(d);
    const Eigen::Vector3d hd = q->h * dv;
    if (grad != nullptr) {
      for (int i = 0; i < 3; ++i) grad[i] = q->g(i) + hd(i);
    }
    return q->g.dot(dv) + 0.5 * dv.dot(hd);
  }
};

// Trust radii tried per start and round, as multiples of its current radius:
// one batched call evaluates them all (a batched backtracking / expansion).
constexpr double kRadiusFactors[] = {2.0, 1.0, 0.5, 0.25, 0.125, 0.0625};
constexpr int kTrialsPerStart = static_cast<int>(std::size(kRadiusFactors));

}  // namespace

CaptureOptimizer::CaptureOptimizer(gp::BatchPredictor& predictor, OptimizerConfig config)
    : predictor_(predictor), config_(config) {
  const CommandBounds& b = config_.bounds;
  if (!(b.phi_max_rad > b.phi_min_rad) || !(b.dl_max_m > 0.0) || !(b.dl_min_m >= 0.0) ||
      !(b.dl_min_m <= b.dl_max_m) || !(b.dtheta_max_rad >= b.dtheta_min_rad) ||
      !std::isfinite(b.phi_min_rad) || !std::isfinite(b.phi_max_rad) || !std::isfinite(b.dl_max_m) ||
      !std::isfinite(b.dtheta_min_rad) || !std::isfinite(b.dtheta_max_rad)) {
    throw std::invalid_argument("CaptureOptimizer: invalid command bounds");
  }
  if (config_.candidate_count < 17 || config_.refine_starts < 0 || config_.max_predict_calls < 1 ||
      !(config_.initial_trust_radius > 0.0) || !(config_.min_trust_radius > 0.0) ||
      !(config_.start_separation >= 0.0)) {
    throw std::invalid_argument("CaptureOptimizer: invalid optimizer settings");
  }
  if (!(config_.metric.z_weight > 0.0) || !std::isfinite(config_.metric.z_weight)) {
    throw std::invalid_argument("CaptureOptimizer: the capture metric's z weight must be finite and > 0");
  }
  set_domain(config_.domain);
  lower_ << b.phi_min_rad, b.dl_min_m, b.dtheta_min_rad;
  upper_ << b.phi_max_rad, b.dl_max_m, b.dtheta_max_rad;
  const Eigen::Vector3d span = upper_ - lower_;
  candidates_.resize(config_.candidate_count, 3);
  const double dtheta_mid = std::clamp(0.0, b.dtheta_min_rad, b.dtheta_max_rad);
  constexpr int kDirections = 16;
  for (int i = 0; i < kDirections; ++i) {
    candidates_.row(i) << lower_(0) + span(0) * (i + 0.5) / kDirections, b.dl_max_m, dtheta_mid;
  }
  candidates_.row(kDirections) << std::clamp(0.0, lower_(0), upper_(0)), b.dl_min_m, dtheta_mid;
  for (int i = kDirections + 1; i < config_.candidate_count; ++i) {
    const int h = i - kDirections;  // Halton index >= 1
    candidates_.row(i) << lower_(0) + span(0) * Halton(h, 2), lower_(1) + span(1) * Halton(h, 3),
        lower_(2) + span(2) * Halton(h, 5);
  }
}

std::pair<double, double> DthetaRange(const CommandBounds& bounds, const StateDomain& domain, double theta_b_rad) {
  const double lo = domain.min(ukf::kThetaB) - theta_b_rad, hi = domain.max(ukf::kThetaB) - theta_b_rad;
  // [dtheta_min, dtheta_max] intersected with [lo, hi]; when they do not
  // meet, the bound of [dtheta_min, dtheta_max] nearest to the range.
  double lower = std::min(std::max(bounds.dtheta_min_rad, lo), bounds.dtheta_max_rad);
  double upper = std::max(std::min(bounds.dtheta_max_rad, hi), bounds.dtheta_min_rad);
  if (lower > upper) {
    if (hi < bounds.dtheta_min_rad) lower = upper = bounds.dtheta_min_rad;
    else lower = upper = bounds.dtheta_max_rad;
  }
  return {lower, upper};
}

void CaptureOptimizer::set_domain(const StateDomain& domain) {
  if (domain.min.hasNaN() || domain.max.hasNaN() || (domain.max - domain.min).minCoeff() < 0.0) {
    throw std::invalid_argument("CaptureOptimizer: invalid state domain (NaN or min > max)");
  }
  config_.domain = domain;
}

namespace {

// Step 1's and every later call's model evaluation: the commands `us`
// (rows) at the clamped estimate in ONE batched Predict, each with its J in
// `metric` and, with `gradient`, dJ/du and the Gauss-Newton Hessian. Counts
// the calls and rows in `result`; a failed or malformed reply sets
// result.error and returns false.
class BatchEvaluator {
 public:
  BatchEvaluator(gp::BatchPredictor& predictor, const RockState& x_query, double x_rb_m, double z_rb_m,
                 const CaptureMetric& metric, OptimizeResult& result, long& total_calls)
      : predictor_(predictor), x_query_(x_query), x_rb_(x_rb_m), z_rb_(z_rb_m), metric_(metric), result_(result),
        total_calls_(total_calls) {}

  bool operator()(const Eigen::MatrixXd& us, std::vector<Point>& out, bool gradient) {
    inputs_.resize(us.rows(), gp::kInputDim);
    for (Eigen::Index i = 0; i < us.rows(); ++i) {
      const rig::BucketAction a = rig::CanonicalAction({us(i, ukf::kPhi), us(i, ukf::kDlB), us(i, ukf::kDthetaB)});
      inputs_.row(i) << x_query_.transpose(), a.phi_rad, a.dL_b_m, a.dtheta_b_rad;
    }
    ++result_.predict_calls;
    ++total_calls_;
    result_.evaluations += static_cast<int>(us.rows());
    const gp::PredictStatus st = predictor_.Predict(inputs_, gradient, pred_);
    if (!st.ok) {
      result_.error = "predict failed: " + st.error;
      return false;
    }
    if (!WellFormed(us.rows(), gradient)) return false;
    out.resize(us.rows());
    for (Eigen::Index i = 0; i < us.rows(); ++i) Score(i, us.row(i).transpose(), gradient, out[i]);
    return true;
  }

 private:
  bool WellFormed(Eigen::Index n, bool gradient) {
    const int g = gp::kOutputDim * gp::kInputDim;
    if (pred_.mean.rows() != n || pred_.mean.cols() != 3 || pred_.variance.rows() != n || pred_.variance.cols() != 3 ||
        (gradient && (pred_.mean_gradient.rows() != n || pred_.mean_gradient.cols() != g ||
                      pred_.variance_gradient.rows() != n || pred_.variance_gradient.cols() != g))) {
      result_.error = gradient ? "predict returned a reply of the wrong shape (gradients requested)"
                               : "predict returned a reply of the wrong shape";
      return false;
    }
    if (!pred_.mean.allFinite() || !pred_.variance.allFinite() ||
        (gradient && (!pred_.mean_gradient.allFinite() || !pred_.variance_gradient.allFinite()))) {
      result_.error = "predict returned non-finite values";
      return false;
    }
    return true;
  }

  void Score(Eigen::Index i, const Command& u, bool gradient, Point& p) const {
    p.u = u;
    p.mean = pred_.mean.row(i).transpose();
    p.variance = pred_.variance.row(i).transpose();
    p.cost = CaptureCost(x_rb_, z_rb_, p.mean, p.variance, metric_);
    if (!gradient) return;
    // J = s^2 + |r|^2 with s = sqrt(Var dx + w Var dz): Gauss-Newton Hessian
    // of the sum of squares, so the variance term has curvature too.
    const Eigen::Vector2d r = CaptureResidual(x_rb_, z_rb_, p.mean, metric_);
    const Eigen::Matrix<double, 2, 3> a = ResidualJacobian(pred_.mean_gradient.row(i), metric_);
    const Eigen::RowVector3d gv = VarianceSumGradient(pred_.variance_gradient.row(i), metric_);
    const double sv = std::sqrt(std::max(VarianceSum(p.variance, metric_), 1e-300));
    const Eigen::RowVector3d gs = gv / (2.0 * sv);
    p.gradient = (gv + 2.0 * r.transpose() * a).transpose();
    p.gauss_newton = 2.0 * (gs.transpose() * gs + a.transpose() * a);
  }

  gp::BatchPredictor& predictor_;
  const RockState& x_query_;
  const double x_rb_, z_rb_;
  const CaptureMetric& metric_;
  OptimizeResult& result_;
  long& total_calls_;
  Eigen::MatrixXd inputs_;
  gp::BatchPrediction pred_;
};

// Step 2's starts: the best candidates (`order`: indices of `evaluated` by
// cost) at least start_separation apart in box-normalised units.
std::vector<Start> DistinctStarts(const std::vector<Point>& evaluated, const std::vector<int>& order,
                                  const Eigen::Vector3d& span, const OptimizerConfig& config) {
  std::vector<Start> starts;
  for (int idx : order) {
    if (static_cast<int>(starts.size()) >= config.refine_starts) break;
    const Eigen::Vector3d un = evaluated[idx].u.cwiseQuotient(span);
    bool far = true;
    for (const Start& s : starts) far = far && (s.at.u.cwiseQuotient(span) - un).norm() >= config.start_separation;
    if (!far) continue;
    Start s;
    s.at = evaluated[idx];
    s.radius = config.initial_trust_radius;
    starts.push_back(s);
  }
  return starts;
}

// Step 2's trial points of one active start: the minimiser of its quadratic
// model within the bounds and each trust radius, written to rows
// s.first_trial .. + kTrialsPerStart of `us`. Returns false (and leaves
// `rows` where it was) when the start is stationary for its model.
bool ProposeTrials(nlopt::opt& sub, Start& s, const Eigen::Vector3d& lower, const Eigen::Vector3d& upper,
                   const Eigen::Vector3d& span, Eigen::MatrixXd& us, Eigen::Index& rows) {
  std::vector<double> lo(3), hi(3), d(3);
  Quadratic q{s.at.gradient, s.at.gauss_newton + s.correction};
  sub.set_min_objective(&Quadratic::Eval, &q);
  s.first_trial = static_cast<int>(rows);
  for (double factor : kRadiusFactors) {
    const double radius = std::min(factor * s.radius, 1.0);
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(std::max(lower(k) - s.at.u(k), -radius * span(k)), 0.0);
      hi[k] = std::max(std::min(upper(k) - s.at.u(k), radius * span(k)), 0.0);
      d[k] = 0.0;
    }
    sub.set_lower_bounds(lo);
    sub.set_upper_bounds(hi);
    double q_min = 0.0;
    try {
      sub.optimize(d, q_min);
    } catch (const std::exception&) {
      // NLopt gave up (roundoff on a flat model): d holds its last iterate.
    }
    const Eigen::Vector3d step(d[0], d[1], d[2]);
    us.row(rows++) = (s.at.u + step).cwiseMax(lower).cwiseMin(upper).transpose();
  }
  const Eigen::Vector3d full = us.row(s.first_trial).transpose() - s.at.u;
  if (full.cwiseQuotient(span).cwiseAbs().maxCoeff() < 1e-12) {
    rows = s.first_trial;
    return false;  // e.g. a bound-constrained minimum
  }
  return true;
}

// Step 2's update of one start from its evaluated trials: it moves to its
// best trial if that lowers J (radius following the winning factor, SR1
// correction of its Hessian), else shrinks; `best` keeps the best point seen.
void AcceptTrials(Start& s, const std::vector<Point>& trials, const Eigen::Vector3d& span, double min_trust_radius,
                  Point& best) {
  int winner = -1;
  for (int t = 0; t < kTrialsPerStart; ++t) {
    const Point& p = trials[s.first_trial + t];
    if (p.cost < best.cost) best = p;
    if (p.cost < s.at.cost && (winner < 0 || p.cost < trials[s.first_trial + winner].cost)) winner = t;
  }
  if (winner < 0) {
    s.radius *= kRadiusFactors[kTrialsPerStart - 1] * 0.5;
  } else {
    const Point& p = trials[s.first_trial + winner];
    const Eigen::Vector3d step = p.u - s.at.u;
    const double step_norm = step.cwiseQuotient(span).cwiseAbs().maxCoeff();
    s.radius = std::max(std::min(kRadiusFactors[winner] * s.radius, 1.0), 2.0 * step_norm);
    // SR1 secant correction so that (H_GN + M) step = change of gradient.
    const Eigen::Vector3d v = p.gradient - s.at.gradient - (p.gauss_newton + s.correction) * step;
    const double vd = v.dot(step);
    if (std::abs(vd) > 1e-8 * v.norm() * step.norm()) {
      s.correction += v * v.transpose() / vd;
    }
    s.at = p;
  }
  if (s.radius < min_trust_radius) s.active = false;
}

}  // namespace

OptimizeResult CaptureOptimizer::Optimize(const RockState& x_hat, OptimizeAlternatives* alternatives) {
  if (!x_hat.allFinite()) throw std::invalid_argument("CaptureOptimizer::Optimize: non-finite estimate");
  OptimizeResult result;
  // The model is asked at the estimate clamped into its domain; dtheta_b is
  // narrowed so theta_b stays (or moves back) inside it.
  const RockState x_query = x_hat.cwiseMax(config_.domain.min).cwiseMin(config_.domain.max);
  Eigen::Vector3d lower = lower_, upper = upper_;
  std::tie(lower(2), upper(2)) = DthetaRange(config_.bounds, config_.domain, x_hat(ukf::kThetaB));
  const Eigen::Vector3d span = (upper - lower).cwiseMax(1e-12);
  const Eigen::Vector3d full_span = (upper_ - lower_).cwiseMax(1e-12);
  BatchEvaluator evaluate(predictor_, x_query, x_hat(ukf::kXrb), x_hat(ukf::kZrb), config_.metric, result,
                          total_predict_calls_);

  // 1. The candidate set, with its dtheta_b column mapped into this step's range.
  Eigen::MatrixXd candidates = candidates_;
  candidates.col(2) = ((candidates_.col(2).array() - lower_(2)) * ((upper(2) - lower(2)) / full_span(2)) + lower(2))
                          .cwiseMax(lower(2))
                          .cwiseMin(upper(2));
  std::vector<Point> evaluated;
  if (!evaluate(candidates, evaluated, /*gradient=*/false)) return result;
  std::vector<int> order(evaluated.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return evaluated[a].cost < evaluated[b].cost; });
  Point best = evaluated[order[0]];
  result.best_candidate_cost = best.cost;

  // 2. Distinct starts, their gradients in one small call: only they need
  // them, and asking the model for gradients at every candidate would double
  // the screening's cost (it is the step's largest batch).
  std::vector<Start> starts = DistinctStarts(evaluated, order, span, config_);
  if (!starts.empty() && result.predict_calls < config_.max_predict_calls) {
    Eigen::MatrixXd at(static_cast<Eigen::Index>(starts.size()), 3);
    for (std::size_t i = 0; i < starts.size(); ++i) at.row(static_cast<Eigen::Index>(i)) = starts[i].at.u.transpose();
    std::vector<Point> with_gradient;
    if (!evaluate(at, with_gradient, /*gradient=*/true)) return result;
    for (std::size_t i = 0; i < starts.size(); ++i) starts[i].at = with_gradient[i];
  } else {
    starts.clear();  // no budget left to refine
  }

  // Trust-region rounds: every active start's trials in one call per round.
  nlopt::opt sub(nlopt::LD_SLSQP, 3);
  sub.set_xtol_abs(1e-14);
  sub.set_maxeval(100);
  std::vector<Point> trials;
  Eigen::MatrixXd us(static_cast<Eigen::Index>(starts.size()) * kTrialsPerStart, 3);
  while (result.predict_calls < config_.max_predict_calls) {
    Eigen::Index rows = 0;
    for (Start& s : starts) {
      if (s.active && !ProposeTrials(sub, s, lower, upper, span, us, rows)) s.active = false;
    }
    if (rows == 0) break;
    if (!evaluate(us.topRows(rows), trials, /*gradient=*/true)) return result;
    for (Start& s : starts) {
      if (s.active) AcceptTrials(s, trials, span, config_.min_trust_radius, best);
    }
  }

  if (alternatives != nullptr) {
    auto scored = [](const Point& p) { return ScoredCommand{p.u, p.cost, p.mean, p.variance}; };
    alternatives->screened.clear();
    for (int idx : order) alternatives->screened.push_back(scored(evaluated[idx]));
    alternatives->local_minima.clear();
    for (const Start& s : starts) alternatives->local_minima.push_back(scored(s.at));
    std::stable_sort(alternatives->local_minima.begin(), alternatives->local_minima.end(),
                     [](const ScoredCommand& a, const ScoredCommand& b) { return a.cost < b.cost; });
  }

  // 3. The best point ever evaluated, reported as scored (phi 0 when dL_b is 0).
  result.ok = true;
  result.error.clear();
  result.u = best.u;
  result.u(ukf::kPhi) = rig::CanonicalAction({best.u(ukf::kPhi), best.u(ukf::kDlB), best.u(ukf::kDthetaB)}).phi_rad;
  result.cost = best.cost;
  result.predicted_mean = best.mean;
  result.predicted_variance = best.variance;
  return result;
}

}  // namespace rockex::control
