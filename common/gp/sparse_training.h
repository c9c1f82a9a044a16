// Fitting a sparse GP: maximise the collapsed bound (collapsed_bound.h)
// over the hyperparameters and the inducing inputs, from a k-means++
// choice of inducing inputs (inducing_inputs.h), with the exact fit's
// standardisation, bounds, starts and multi-start L-BFGS (training.h).
#pragma once

#include <Eigen/Core>
#include <string>

#include "gp/kernel.h"
#include "gp/training.h"

namespace rockex::gp {

// M for N rows when the caller does not choose: N / 8 rounded up, within
// [64, 256], and never more than N.
Eigen::Index DefaultInducingSize(Eigen::Index n);

struct SparseFitOptions {
  FitOptions fit;                  // restarts, seed, evaluations per restart, tolerance: as the exact fit
  Eigen::Index inducing_size = 0;  // M, 1 <= M <= N; 0: DefaultInducingSize(N)
  bool optimise_inducing = true;   // false: Z stays at the k-means++ choice, only gamma is fitted
  // Large N: with 0 < restart_rows < N the restarts run on a random subset
  // of restart_rows rows (seeded by fit.seed; Z drawn from it), and their
  // best point is then refined on all N rows for refine_evaluations (>= 1)
  // evaluations: restarts x evaluations x O(restart_rows M^2) +
  // refine_evaluations x O(N M^2) instead of restarts x evaluations x
  // O(N M^2). 0 or N <= restart_rows: every restart on all rows.
  Eigen::Index restart_rows = 0;
  int refine_evaluations = 100;
  // FitSparseRockMotionModel only: outputs fitted at once on this many
  // threads (1: one after the other); the result does not depend on it.
  int threads = 1;
};

struct SparseGpFitResult {
  bool ok = false;
  std::string error;                  // when !ok: every restart failed numerically
  GpHyperparameters hyperparameters;  // raw units
  Eigen::MatrixXd inducing_inputs;    // M x D, raw units
  double bound = 0.0;                 // F at the optimum, raw units (nats), <= log p(y)
  double initial_bound = 0.0;         // F at start 0 (on the restarts' rows)
  int restarts_ok = 0;
  int evaluations = 0;                // over all restarts
};

// inputs: N x D (N >= 2, finite), outputs: N (finite). The parameters are
// theta (D + 2 log hyperparameters, in the exact fit's box) and Z in
// standardised units, each coordinate within the data's range widened by
// one standard deviation; M D + D + 2 in all. Restart k starts from the
// exact fit's start k and a k-means++ choice seeded by it. progress reports
// -F (raw units) in FitProgress::nll; with a restart subset (restart_rows)
// the refinement on all rows is reported as one more restart (restart =
// restarts, of restarts + 1), its -F on all N rows. Throws std::invalid_argument on bad
// sizes, non-finite data, M > N or bad options. Cost: restarts x
// evaluations x O(N M^2); one CollapsedBoundEvaluator serves them all.
SparseGpFitResult FitSparseGaussianProcess(const Eigen::MatrixXd& inputs, const Eigen::VectorXd& outputs,
                                           const SparseFitOptions& options, const FitProgressFn& progress = {});

}  // namespace rockex::gp
