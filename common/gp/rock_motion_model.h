// The rock-motion model: three independent GPs (paper eq. 8-13), one per
// output y = [dx_rb, dz_rb, dtheta_r], over xi (8 inputs), behind the
// BatchPredictor interface. A model is of one kind for all outputs: exact
// GPs (gaussian_process.h) or sparse variational ones
// (sparse_gaussian_process.h); its users see no difference. Either kind has
// a prior mean m(xi) (mean_function.h; the paper's is zero): the GPs are
// conditioned on y - m(X) and a prediction is m(xi) plus theirs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

#include "gp/gaussian_process.h"
#include "gp/kernel.h"
#include "gp/mean_function.h"
#include "gp/predictor.h"
#include "gp/sparse_gaussian_process.h"
#include "gp/sparse_training.h"
#include "gp/training.h"

namespace rockex::gp {

using OutputHyperparameters = std::array<GpHyperparameters, kOutputDim>;
using OutputInducingInputs = std::array<Eigen::MatrixXd, kOutputDim>;  // M_j x 8 each, raw units

enum class ModelKind {
  kExact,              // N x N factorisation, eq. 8-9 as written
  kSparseVariational,  // M inducing inputs per output, the collapsed bound (Titsias 2009)
};
// "exact" | "sparse_variational": the name in tool output.
const char* ModelKindName(ModelKind kind);

class RockMotionModel final : public BatchPredictor {
 public:
  // Conditions the three GPs on inputs (N x 8) and outputs (N x 3) with
  // raw-unit hyperparameters (of the residuals y - m(xi), see `mean`).
  // Throws std::invalid_argument on wrong sizes, non-finite data or invalid
  // hyperparameters; returns nullptr with `*error` set when a covariance
  // cannot be factorised (cholesky.h).
  static std::unique_ptr<RockMotionModel> Create(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                                 const OutputHyperparameters& hyperparameters, std::string* error,
                                                 MeanFunction mean = MeanFunction::kZero);
  // The sparse kind: output j summarised by inducing[j] (M_j x 8, M_j >= 1;
  // M_j > N is allowed but pointless). Throws and fails as Create.
  static std::unique_ptr<RockMotionModel> CreateSparse(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                                       const OutputHyperparameters& hyperparameters,
                                                       const OutputInducingInputs& inducing, std::string* error,
                                                       MeanFunction mean = MeanFunction::kZero);

  // BatchPredictor: mean and predictive variance (n x 3) for the n x 8
  // `inputs`; with want_gradient also n x 24 input gradients. Bad input
  // (wrong width, n = 0, non-finite) is a !ok status, not an exception.
  // Thread-safe (const underneath): several threads may predict at once.
  PredictStatus Predict(const Eigen::MatrixXd& inputs, bool want_gradient, BatchPrediction& out) override;
  PredictStatus PredictBatch(const Eigen::MatrixXd& inputs, bool want_gradient, BatchPrediction& out) const;

  const Eigen::MatrixXd& training_inputs() const { return inputs_; }    // N x 8
  const Eigen::MatrixXd& training_outputs() const { return outputs_; }  // N x 3, y itself (not y - m)
  Eigen::Index training_size() const { return inputs_.rows(); }
  ModelKind kind() const { return kind_; }
  MeanFunction mean_function() const { return mean_; }
  // Every accessor taking `output` throws std::out_of_range unless it is in
  // [0, 3); those of one kind throw std::logic_error on a model of the other.
  const GpHyperparameters& hyperparameters(int output) const;
  double jitter(int output) const;                                // diagonal jitter of K_y (exact) or Kuu (sparse)
  const GaussianProcess& output_gp(int output) const;             // exact only
  const SparseGaussianProcess& sparse_output_gp(int output) const;  // sparse only: Z, bound, ...
  // The largest M_j of a sparse model; 0 for an exact one (ModelStatus's M).
  Eigen::Index inducing_size() const;
  // Sparse only: absorbs K more rows (inputs K x 8, outputs K x 3, finite)
  // with the hyperparameters and inducing inputs unchanged, O(K M^2) per
  // output (SparseGaussianProcess::AddRows) plus one O(M^3 / 3) repacking
  // for the fast prediction path (PreparePrediction), and appends them to the
  // training record (a copy of the N + K rows, no arithmetic; the GPs absorb
  // y - m of the rows). Throws
  // std::invalid_argument on bad rows (the model is then unchanged).
  // Not thread-safe with Predict.
  void AddRows(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs);
  // Exact only: fits and installs every output's variance calibration
  // (gaussian_process.h: VarianceCalibration). Not thread-safe with Predict.
  std::array<VarianceCalibrationFit, kOutputDim> CalibrateVariances();
  // Exact only: installs (or, with empty scores, removes) one output's
  // calibration; throws as GaussianProcess::SetVarianceCalibration.
  void SetVarianceCalibration(int output, VarianceCalibration calibration);
  bool variance_calibrated() const {
    return kind_ == ModelKind::kExact && gps_[0]->variance_calibration().enabled();
  }
  Eigen::VectorXd input_min() const { return inputs_.colwise().minCoeff().transpose(); }  // 8, training range
  Eigen::VectorXd input_max() const { return inputs_.colwise().maxCoeff().transpose(); }

 private:
  RockMotionModel() = default;
  static void CheckShapes(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs);
  ModelKind kind_ = ModelKind::kExact;
  MeanFunction mean_ = MeanFunction::kZero;
  Eigen::MatrixXd inputs_;
  Eigen::MatrixXd outputs_;
  std::array<std::optional<GaussianProcess>, kOutputDim> gps_;           // exact kind
  std::array<std::optional<SparseGaussianProcess>, kOutputDim> sparse_;  // sparse kind
};

struct RockMotionFitResult {
  bool ok = false;
  std::string error;
  std::array<GpFitResult, kOutputDim> outputs;  // per output: hyperparameters, NLL, ...
  std::unique_ptr<RockMotionModel> model;       // when ok
};

// Fits the three GPs independently (training.h) to y - m(X) and conditions
// the model. output_progress(j, p) is called after each restart of output
// j. Seeds differ per output (options.seed + j). Throws as FitGaussianProcess.
RockMotionFitResult FitRockMotionModel(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                       const FitOptions& options,
                                       const std::function<void(int output, const FitProgress&)>& output_progress = {},
                                       MeanFunction mean = MeanFunction::kZero);

struct SparseRockMotionFitResult {
  bool ok = false;
  std::string error;
  std::array<SparseGpFitResult, kOutputDim> outputs;  // per output: hyperparameters, Z, bound, ...
  std::unique_ptr<RockMotionModel> model;             // the sparse kind, when ok
};

// Fits three sparse GPs independently (sparse_training.h), seeds
// options.fit.seed + j, on options.threads threads at once (output_progress
// then runs under a lock, one call at a time), and conditions the model.
// Throws as FitSparseGaussianProcess.
SparseRockMotionFitResult FitSparseRockMotionModel(
    const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs, const SparseFitOptions& options,
    const std::function<void(int output, const FitProgress&)>& output_progress = {},
    MeanFunction mean = MeanFunction::kZero);

}  // namespace rockex::gp
