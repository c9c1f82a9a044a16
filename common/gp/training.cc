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

struct Objective {
  NllEvaluator* evaluator = nullptr;  // shared by every restart: its N x N buffers are reused
  int evaluations = 0;
  double best_value = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_theta;
  nlopt::opt* opt = nullptr;
};

double Evaluate(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* obj = static_cast<Objective*>(data);
  ++obj->evaluations;
  const Eigen::VectorXd theta = Eigen::Map<const Eigen::VectorXd>(x.data(), static_cast<Eigen::Index>(x.size()));
  const NllResult r = obj->evaluator->Evaluate(FromLogHyperparameters(theta, 0.0), !grad.empty());
  if (!r.ok || (!grad.empty() && !r.gradient.allFinite())) {
    obj->opt->force_stop();
    return std::numeric_limits<double>::max();
  }
  for (std::size_t i = 0; i < grad.size(); ++i) grad[i] = r.gradient[static_cast<Eigen::Index>(i)];
  if (r.value < obj->best_value) {
    obj->best_value = r.value;
    obj->best_theta = theta;
  }
  return r.value;
}

// Standard deviation used for scaling; 1 for a (numerically) constant
// column, whose spread is only rounding and must not become a length unit.
double ScaleOf(const Eigen::VectorXd& v) {
  const double mean = v.mean();
  const double s = std::sqrt((v.array() - mean).square().mean());
  const double floor = 1e-9 * std::max(std::abs(mean), std::numeric_limits<double>::min());
  return s > floor && std::isfinite(s) ? s : 1.0;
}

}  // namespace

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

  // Standardise (a constant column keeps scale 1).
  Eigen::VectorXd x_std(dim);
  for (Eigen::Index d = 0; d < dim; ++d) x_std[d] = ScaleOf(inputs.col(d));
  const Eigen::RowVectorXd x_mean = inputs.colwise().mean();
  const Eigen::MatrixXd xs = ((inputs.rowwise() - x_mean).array().rowwise() / x_std.transpose().array()).matrix();
  const double y_mean = outputs.mean();
  const double y_std = ScaleOf(outputs);
  const Eigen::VectorXd ys = (outputs.array() - y_mean) / y_std;
  const double nll_offset = static_cast<double>(n) * std::log(y_std);  // NLL_raw = NLL_std + N log(y_std)

  const Eigen::Index np = NumLogHyperparameters(dim);
  std::vector<double> lower(static_cast<std::size_t>(np)), upper(static_cast<std::size_t>(np));
  for (Eigen::Index d = 0; d < dim; ++d) {
    lower[static_cast<std::size_t>(d)] = std::log(kMinLength);
    upper[static_cast<std::size_t>(d)] = std::log(kMaxLength);
  }
  lower[static_cast<std::size_t>(dim)] = std::log(kMinSignal);
  upper[static_cast<std::size_t>(dim)] = std::log(kMaxSignal);
  lower[static_cast<std::size_t>(dim + 1)] = std::log(kMinNoise);
  upper[static_cast<std::size_t>(dim + 1)] = std::log(kMaxNoise);

  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> log_len(std::log(0.3), std::log(10.0));
  std::uniform_real_distribution<double> log_sig(std::log(0.1), std::log(10.0));
  std::uniform_real_distribution<double> log_noise(std::log(1e-3), std::log(0.5));

  NllEvaluator evaluator(xs, ys);
  GpFitResult result;
  double best = std::numeric_limits<double>::infinity();
  Eigen::VectorXd best_theta;
  for (int restart = 0; restart < options.restarts; ++restart) {
    std::vector<double> x(static_cast<std::size_t>(np));
    for (Eigen::Index d = 0; d < dim; ++d) x[static_cast<std::size_t>(d)] = restart == 0 ? std::log(2.0) : log_len(rng);
    x[static_cast<std::size_t>(dim)] = restart == 0 ? 0.0 : log_sig(rng);
    x[static_cast<std::size_t>(dim + 1)] = restart == 0 ? std::log(0.1) : log_noise(rng);

    nlopt::opt opt(nlopt::LD_LBFGS, static_cast<unsigned>(np));
    Objective obj;
    obj.evaluator = &evaluator;
    obj.opt = &opt;
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(Evaluate, &obj);
    opt.set_maxeval(options.max_evaluations);
    opt.set_ftol_rel(options.relative_tolerance);
    if (restart == 0) {
      std::vector<double> no_grad;
      const double v0 = Evaluate(x, no_grad, &obj);
      result.initial_nll = v0 + nll_offset;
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
    p.ok = std::isfinite(obj.best_value) && obj.best_theta.size() == np;
    if (p.ok) {
      ++result.restarts_ok;
      p.nll = obj.best_value + nll_offset;
      if (obj.best_value < best) {
        best = obj.best_value;
        best_theta = obj.best_theta;
      }
    }
    p.best_nll = best + nll_offset;
    if (progress) progress(p);
  }
  if (result.restarts_ok == 0) {
    result.error = "every restart failed: the covariance could not be factorised";
    return result;
  }
  const GpHyperparameters hs = FromLogHyperparameters(best_theta, 0.0);
  result.hyperparameters.length_scales = hs.length_scales.cwiseProduct(x_std);
  result.hyperparameters.signal_variance = hs.signal_variance * y_std * y_std;
  result.hyperparameters.noise_variance = hs.noise_variance * y_std * y_std;
  result.hyperparameters.prior_mean = y_mean;
  result.nll = best + nll_offset;
  result.ok = true;
  return result;
}

}  // namespace rockex::gp
