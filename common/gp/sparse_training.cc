// Sparse GP fitting (see sparse_training.h).
#include "gp/sparse_training.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "gp/collapsed_bound.h"
#include "gp/inducing_inputs.h"
#include "gp/marginal_likelihood.h"

namespace rockex::gp {

Eigen::Index DefaultInducingSize(Eigen::Index n) {
  const Eigen::Index m = std::clamp<Eigen::Index>((n + 7) / 8, 64, 256);
  return std::min(m, n);
}

SparseGpFitResult FitSparseGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                           const SparseFitOptions& options, const FitProgressFn& progress) {
  const Eigen::Index n = inputs.rows();
  const Eigen::Index dim = inputs.cols();
  if (n < 2 || outputs.size() != n || dim < 1) {
    throw std::invalid_argument("FitSparseGaussianProcess: need N >= 2 inputs (N x D) and N outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("FitSparseGaussianProcess: training data has non-finite values");
  }
  const Eigen::Index m = options.inducing_size == 0 ? DefaultInducingSize(n) : options.inducing_size;
  if (m < 1 || m > n) {
    throw std::invalid_argument("FitSparseGaussianProcess: need 1 <= M <= N inducing inputs, got M = " +
                                std::to_string(m) + " for N = " + std::to_string(n));
  }

  if (options.restart_rows < 0 || options.refine_evaluations < 1 || options.threads < 1) {
    throw std::invalid_argument("FitSparseGaussianProcess: need restart_rows >= 0, refine_evaluations >= 1, threads >= 1");
  }

  const Standardisation st = StandardisationOf(inputs, outputs);
  const Eigen::MatrixXd xs = st.Inputs(inputs);
  const Eigen::VectorXd ys = st.Outputs(outputs);
  // The restarts' rows: all, or a random subset (sorted, so the subset keeps the data's order).
  const bool subset = options.restart_rows > 0 && options.restart_rows < n && m <= options.restart_rows;
  Eigen::MatrixXd xs_restarts;
  Eigen::VectorXd ys_restarts;
  if (subset) {
    std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
    std::iota(idx.begin(), idx.end(), Eigen::Index{0});
    std::mt19937_64 rng(options.fit.seed ^ 0x5eed5eedULL);
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(static_cast<std::size_t>(options.restart_rows));
    std::sort(idx.begin(), idx.end());
    xs_restarts = xs(idx, Eigen::all);
    ys_restarts = ys(idx);
  }
  const Eigen::MatrixXd& x_fit = subset ? xs_restarts : xs;
  // -F_raw = -F_std + N log(y_std), N the rows the objective sums over.
  auto offset_for = [&](Eigen::Index rows) { return static_cast<double>(rows) * std::log(st.output_scale); };
  auto evaluator = std::make_unique<CollapsedBoundEvaluator>(x_fit, subset ? ys_restarts : ys);
  const Eigen::Index nh = NumLogHyperparameters(dim);
  const Eigen::Index nz = options.optimise_inducing ? m * dim : 0;

  MultiStartProblem problem;
  LogHyperparameterBounds(dim, problem.lower, problem.upper);
  const Eigen::RowVectorXd lo = xs.colwise().minCoeff().array() - 1.0;
  const Eigen::RowVectorXd hi = xs.colwise().maxCoeff().array() + 1.0;
  for (Eigen::Index k = 0; k < m && nz > 0; ++k) {
    for (Eigen::Index d = 0; d < dim; ++d) {
      problem.lower.push_back(lo[d]);
      problem.upper.push_back(hi[d]);
    }
  }
  // Z of each restart, fixed for it when Z is not optimised (theta then holds gamma only).
  std::vector<Eigen::MatrixXd> starts_z;
  problem.start = [&](int restart, std::mt19937_64& rng) {
    std::vector<double> x = LogHyperparameterStart(restart, dim, rng);
    starts_z.push_back(ChooseInducingInputs(x_fit, m, rng()));
    const Eigen::MatrixXd& z = starts_z.back();
    for (Eigen::Index k = 0; k < m && nz > 0; ++k) {
      for (Eigen::Index d = 0; d < dim; ++d) x.push_back(z(k, d));
    }
    return x;
  };
  auto inducing_of = [&](const Eigen::VectorXd& theta) -> Eigen::MatrixXd {
    if (nz == 0) return starts_z.back();
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        theta.data() + nh, m, dim);
  };
  problem.evaluate = [&](const Eigen::VectorXd& theta, double& value, Eigen::VectorXd* gradient) {
    const BoundResult r =
        evaluator->Evaluate(FromLogHyperparameters(theta.head(nh), 0.0), inducing_of(theta), gradient != nullptr);
    if (!r.ok) return false;
    value = -r.value;
    if (gradient != nullptr) {
      gradient->head(nh) = -r.hyperparameter_gradient;
      if (nz > 0) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(gradient->data() + nh, m,
                                                                                             dim) = -r.inducing_gradient;
      }
    }
    return true;
  };

  // Which restart's Z belongs to the best point, when Z is not optimised.
  int best_restart = -1;
  double best_seen = std::numeric_limits<double>::infinity();
  const FitProgressFn track = [&](const FitProgress& p) {
    if (p.ok && p.nll < best_seen) {
      best_seen = p.nll;
      best_restart = p.restart;
    }
    if (progress) progress(p);
  };
  const int restarts = options.fit.restarts;
  const FitProgressFn report = [&](const FitProgress& p) {
    FitProgress q = p;
    if (subset) q.restarts = restarts + 1;  // the refinement on all rows is the last
    track(q);
  };
  MultiStartResult fit = MinimiseMultiStart(problem, options.fit, offset_for(x_fit.rows()), report);
  SparseGpFitResult result;
  result.initial_bound = -fit.initial_value;
  result.restarts_ok = fit.restarts_ok;
  result.evaluations = fit.evaluations;
  if (fit.restarts_ok == 0) {
    result.error = "every restart failed: the inducing covariance could not be factorised";
    return result;
  }
  if (subset) {
    // The best restart's point, refined on all rows (one start, no random draw).
    const Eigen::VectorXd best = fit.best_x;
    if (nz == 0) starts_z.push_back(starts_z[static_cast<std::size_t>(best_restart)]);
    evaluator.reset();  // its M x restart_rows buffers
    evaluator = std::make_unique<CollapsedBoundEvaluator>(xs, ys);
    problem.start = [&best](int, std::mt19937_64&) { return std::vector<double>(best.data(), best.data() + best.size()); };
    FitOptions refine = options.fit;
    refine.restarts = 1;
    refine.max_evaluations = options.refine_evaluations;
    const FitProgressFn refine_report = [&](const FitProgress& p) {
      FitProgress q = p;
      q.restart = restarts;
      q.restarts = restarts + 1;
      if (progress) progress(q);
    };
    const MultiStartResult refined = MinimiseMultiStart(problem, refine, offset_for(n), refine_report);
    result.evaluations += refined.evaluations;
    if (refined.restarts_ok == 0) {
      result.error = "the refinement on all rows failed: the inducing covariance could not be factorised";
      return result;
    }
    fit.best_x = refined.best_x;
    fit.best_value = refined.best_value;
    best_restart = static_cast<int>(starts_z.size()) - 1;
  }
  const double offset = offset_for(n);
  const Eigen::MatrixXd z_std =
      nz > 0 ? inducing_of(fit.best_x) : starts_z[static_cast<std::size_t>(best_restart)];
  result.hyperparameters = st.RawHyperparameters(FromLogHyperparameters(fit.best_x.head(nh), 0.0));
  result.inducing_inputs =
      (z_std.array().rowwise() * st.input_scale.transpose().array()).rowwise() + st.input_mean.array();
  result.bound = -(fit.best_value + offset);
  result.ok = true;
  return result;
}

}  // namespace rockex::gp
