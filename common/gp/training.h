// Hyperparameter fitting by maximum marginal likelihood (paper eq. 11):
// NLopt LD_LBFGS on the analytic gradient, several seeded restarts.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "gp/kernel.h"

namespace rockex::gp {

// Fitting happens on standardised data (each input column and the output
// shifted to zero mean and scaled to unit standard deviation, a constant
// column scaled by 1); the result is converted back to raw units exactly,
// so the returned hyperparameters reproduce the fitted model in eq. 8-10
// with raw data. The prior mean is the training-output mean (not optimised).
// Bounds, in standardised units (raw = standardised * column std, variances
// * output variance):
//   length scale l_d      in [1e-2, 1e3]
//   signal variance sf^2  in [1e-4, 1e3]
//   noise variance sn^2   in [1e-6, 10], i.e. noise std >= 1e-3 output std,
// which keeps K_y well conditioned and stops the noise collapsing onto
// the data (an exact-interpolation optimum with NLL -> -inf).
struct FitOptions {
  int restarts = 3;                // >= 1: start 0 is l = 2, sf^2 = 1, sn^2 = 0.1; others seeded random
  std::uint64_t seed = 1;          // seeds the random starts
  int max_evaluations = 200;       // NLL evaluations per restart, >= 1
  double relative_tolerance = 1e-6;  // NLopt ftol_rel
};

struct FitProgress {
  int restart = 0;          // 0-based
  int restarts = 0;         // total
  bool ok = false;          // this restart produced a finite optimum
  double nll = 0.0;         // this restart's final NLL (raw units), when ok
  double best_nll = 0.0;    // best so far over restarts
  int evaluations = 0;      // NLL evaluations this restart used
};
using FitProgressFn = std::function<void(const FitProgress&)>;

struct GpFitResult {
  bool ok = false;
  std::string error;                 // when !ok: every restart failed numerically
  GpHyperparameters hyperparameters; // raw units
  double nll = 0.0;                  // NLL at the optimum, raw units (nats)
  double initial_nll = 0.0;          // NLL at start 0, raw units
  int restarts_ok = 0;
  int evaluations = 0;               // over all restarts
};

// The standardisation of the fits above: column means and scales (the
// standard deviation; 1 for a numerically constant column).
struct Standardisation {
  Eigen::RowVectorXd input_mean;  // D
  Eigen::VectorXd input_scale;    // D, > 0
  double output_mean = 0.0;
  double output_scale = 1.0;      // > 0
  Eigen::MatrixXd Inputs(const Eigen::MatrixXd& raw) const;    // (raw - mean) / scale, row by row
  Eigen::VectorXd Outputs(const Eigen::VectorXd& raw) const;
  // Standardised-unit hyperparameters in raw units (prior mean = output mean).
  GpHyperparameters RawHyperparameters(const GpHyperparameters& standardised) const;
};
Standardisation StandardisationOf(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs);

// The box of the D + 2 log hyperparameters (marginal_likelihood.h order)
// in standardised units, the ranges above.
void LogHyperparameterBounds(Eigen::Index input_dim, std::vector<double>& lower, std::vector<double>& upper);
// Start `restart` of a fit: restart 0 is l = 2, sf^2 = 1, sn^2 = 0.1, the
// others log-uniform in l [0.3, 10], sf^2 [0.1, 10], sn^2 [1e-3, 0.5] drawn from rng.
std::vector<double> LogHyperparameterStart(int restart, Eigen::Index input_dim, std::mt19937_64& rng);

// The multi-start loop every fit runs: NLopt LD_LBFGS in a box from
// options.restarts starts, each at most options.max_evaluations
// evaluations; a failed evaluation (evaluate returns false) stops that
// restart, keeping its best point so far.
struct MultiStartProblem {
  std::vector<double> lower, upper;  // the box; the number of parameters is their size
  // Start of restart k (inside the box), drawing from the loop's rng (seeded with options.seed).
  std::function<std::vector<double>(int restart, std::mt19937_64& rng)> start;
  // The objective at x and, when gradient is not null, its gradient (sized by the caller).
  std::function<bool(const Eigen::VectorXd& x, double& value, Eigen::VectorXd* gradient)> evaluate;
};
struct MultiStartResult {
  int restarts_ok = 0;
  int evaluations = 0;
  double best_value = 0.0;   // when restarts_ok > 0
  Eigen::VectorXd best_x;
  double initial_value = 0.0;  // at start 0
};
// progress gets each restart's values plus report_offset (the raw-unit
// shift of a standardised objective). Throws std::invalid_argument on bad options.
MultiStartResult MinimiseMultiStart(const MultiStartProblem& problem, const FitOptions& options, double report_offset,
                                    const FitProgressFn& progress);

// inputs: N x D (N >= 2, finite), outputs: N (finite). Throws
// std::invalid_argument on bad sizes, non-finite data or options. Calls
// `progress` after each restart. Cost: restarts x evaluations x O(N^3); one
// NllEvaluator (2 N^2 doubles of workspace) serves every evaluation.
GpFitResult FitGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                               const FitOptions& options, const FitProgressFn& progress = {});

}  // namespace rockex::gp
