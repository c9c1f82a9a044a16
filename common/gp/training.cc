// Maximum-likelihood fitting (see training.h).
#include "gp/training.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <random>
#include <stdexcept>
#include <vector>

#include "gp/marginal_likelihood.h"

namespace rockex::gp {
namespace {

constexpr double kMinLength = 1e-2, kMaxLength = 1e3;
constexpr double kMinSignal = 1e-4, kMaxSignal = 1e3;
constexpr double kMinNoise = 1e-6, kMaxNoise = 10.0;

// Standard deviation used for scaling; 1 for a (numerically) constant
// column, whose spread is only rounding and must not become a length unit.
double ScaleOf(const Eigen::VectorXd& v) {
  const double mean = v.mean();
  const double s = std::sqrt((v.array() - mean).square().mean());
  const double floor = 1e-9 * std::max(std::abs(mean), std::numeric_limits<double>::min());
  return s > floor && std::isfinite(s) ? s : 1.0;
}

struct Objective {
  const MultiStartProblem* problem = nullptr;
  int evaluations = 0;
  double best_value = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_x;
  Eigen::VectorXd gradient;
  nlopt::opt* opt = nullptr;
};

double Evaluate(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* obj = static_cast<Objective*>(data);
  ++obj->evaluations;
  const Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  double value = 0.0;
  obj->gradient.resize(theta.size());
  const bool ok = obj->problem->evaluate(theta, value, grad.empty() ? nullptr : &obj->gradient);
  if (!ok || !std::isfinite(value) || (!grad.empty() && !obj->gradient.allFinite())) {
    obj->opt->force_stop();
    return std::numeric_limits<double>::max();
  }
  for (std::size_t i = 0; i < grad.size(); ++i) grad[i] = obj->gradient[static_cast<Eigen::Index>(i)];
  if (value < obj->best_value) {
    obj->best_value = value;
    obj->best_x = theta;
  }
  return value;
}

}  // namespace

Eigen::MatrixXd Standardisation::Inputs(const Eigen::MatrixXd& raw) const {
  return ((raw.rowwise() - input_mean).array().rowwise() / input_scale.transpose().array()).matrix();
}

Eigen::VectorXd Standardisation::Outputs(const Eigen::VectorXd& raw) const {
  return (raw.array() - output_mean) / output_scale;
}

GpHyperparameters Standardisation::RawHyperparameters(const GpHyperparameters& hs) const {
  GpHyperparameters h;
  h.length_scales = hs.length_scales.cwiseProduct(input_scale);
  h.signal_variance = hs.signal_variance * output_scale * output_scale;
  h.noise_variance = hs.noise_variance * output_scale * output_scale;
  h.prior_mean = output_mean;
  return h;
}

Standardisation StandardisationOf(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs) {
  Standardisation s;
  s.input_scale.resize(inputs.cols());
  for (Eigen::Index d = 0; d < inputs.cols(); ++d) s.input_scale[d] = ScaleOf(inputs.col(d));
  s.input_mean = inputs.colwise().mean();
  s.output_mean = outputs.mean();
  s.output_scale = ScaleOf(outputs);
  return s;
}

void LogHyperparameterBounds(Eigen::Index dim, std::vector<double>& lower, std::vector<double>& upper) {
  const auto np = static_cast<std::size_t>(NumLogHyperparameters(dim));
  lower.assign(np, std::log(kMinLength));
  upper.assign(np, std::log(kMaxLength));
  lower[static_cast<std::size_t>(dim)] = std::log(kMinSignal);
  upper[static_cast<std::size_t>(dim)] = std::log(kMaxSignal);
  lower[static_cast<std::size_t>(dim + 1)] = std::log(kMinNoise);
  upper[static_cast<std::size_t>(dim + 1)] = std::log(kMaxNoise);
}

std::vector<double> LogHyperparameterStart(int restart, Eigen::Index dim, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> log_len(std::log(0.3), std::log(10.0));
  std::uniform_real_distribution<double> log_sig(std::log(0.1), std::log(10.0));
  std::uniform_real_distribution<double> log_noise(std::log(1e-3), std::log(0.5));
  std::vector<double> x(static_cast<std::size_t>(NumLogHyperparameters(dim)));
  for (Eigen::Index d = 0; d < dim; ++d) x[static_cast<std::size_t>(d)] = restart == 0 ? std::log(2.0) : log_len(rng);
  x[static_cast<std::size_t>(dim)] = restart == 0 ? 0.0 : log_sig(rng);
  x[static_cast<std::size_t>(dim + 1)] = restart == 0 ? std::log(0.1) : log_noise(rng);
  return x;
}

MultiStartResult MinimiseMultiStart(const MultiStartProblem& problem, const FitOptions& options, double report_offset,
                                    const FitProgressFn& progress) {
  if (options.restarts < 1 || options.max_evaluations < 1 || !(options.relative_tolerance >= 0.0)) {
    throw std::invalid_argument("fit: restarts and max_evaluations must be >= 1");
  }
  if (problem.lower.empty() || problem.lower.size() != problem.upper.size() || !problem.start || !problem.evaluate) {
    throw std::invalid_argument("fit: the problem needs a box, a start and an objective");
  }
  const auto np = static_cast<unsigned>(problem.lower.size());
  std::mt19937_64 rng(options.seed);
  MultiStartResult result;
  double best = std::numeric_limits<double>::infinity();
  for (int restart = 0; restart < options.restarts; ++restart) {
    std::vector<double> x = problem.start(restart, rng);
    if (x.size() != np) throw std::invalid_argument("fit: a start has the wrong number of parameters");
    nlopt::opt opt(nlopt::LD_LBFGS, np);
    Objective obj;
    obj.problem = &problem;
    obj.opt = &opt;
    opt.set_lower_bounds(problem.lower);
    opt.set_upper_bounds(problem.upper);
    opt.set_min_objective(Evaluate, &obj);
    opt.set_maxeval(options.max_evaluations);
    opt.set_ftol_rel(options.relative_tolerance);
    if (restart == 0) {
      std::vector<double> no_grad;
      result.initial_value = Evaluate(x, no_grad, &obj) + report_offset;
    }
    double f = 0.0;
    try {
      opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited&) {  // converged as far as rounding allows: keep the best point
    } catch (const nlopt::forced_stop&) {       // a factorisation failed: keep the best point so far
    } catch (const std::exception&) {           // other NLopt failure: the best point so far, if any
    }
    result.evaluations += obj.evaluations;
    FitProgress p;
    p.restart = restart;
    p.restarts = options.restarts;
    p.evaluations = obj.evaluations;
    p.ok = std::isfinite(obj.best_value) && obj.best_x.size() == static_cast<Eigen::Index>(np);
    if (p.ok) {
      ++result.restarts_ok;
      p.nll = obj.best_value + report_offset;
      if (obj.best_value < best) {
        best = obj.best_value;
        result.best_x = obj.best_x;
      }
    }
    p.best_nll = best + report_offset;
    if (progress) progress(p);
  }
  result.best_value = best;
  return result;
}

GpFitResult FitGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                               const FitOptions& options, const FitProgressFn& progress) {
  const Eigen::Index n = inputs.rows();
  const Eigen::Index dim = inputs.cols();
  if (n < 2 || outputs.size() != n || dim < 1) {
    throw std::invalid_argument("FitGaussianProcess: need N >= 2 inputs (N x D) and N outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("FitGaussianProcess: training data has non-finite values");
  }
  if (options.restarts < 1 || options.max_evaluations < 1 || !(options.relative_tolerance >= 0.0)) {
    throw std::invalid_argument("FitGaussianProcess: restarts and max_evaluations must be >= 1");
  }

  const Standardisation st = StandardisationOf(inputs, outputs);
  const double nll_offset = static_cast<double>(n) * std::log(st.output_scale);  // NLL_raw = NLL_std + N log(y_std)
  NllEvaluator evaluator(st.Inputs(inputs), st.Outputs(outputs));  // its N x N buffers serve every restart
  MultiStartProblem problem;
  LogHyperparameterBounds(dim, problem.lower, problem.upper);
  problem.start = [dim](int restart, std::mt19937_64& rng) { return LogHyperparameterStart(restart, dim, rng); };
  problem.evaluate = [&evaluator](const Eigen::VectorXd& theta, double& value, Eigen::VectorXd* gradient) {
    const NllResult r = evaluator.Evaluate(FromLogHyperparameters(theta, 0.0), gradient != nullptr);
    if (!r.ok) return false;
    value = r.value;
    if (gradient != nullptr) *gradient = r.gradient;
    return true;
  };
  const MultiStartResult m = MinimiseMultiStart(problem, options, nll_offset, progress);
  GpFitResult result;
  result.initial_nll = m.initial_value;
  result.restarts_ok = m.restarts_ok;
  result.evaluations = m.evaluations;
  if (m.restarts_ok == 0) {
    result.error = "every restart failed: the covariance could not be factorised";
    return result;
  }
  result.hyperparameters = st.RawHyperparameters(FromLogHyperparameters(m.best_x, 0.0));
  result.nll = m.best_value + nll_offset;
  result.ok = true;
  return result;
}

}  // namespace rockex::gp
