// The rock-motion model: three independent GPs (paper eq. 8-13), one per
// output y = [dx_rb, dz_rb, dtheta_r], over xi (8 inputs), behind the
// BatchPredictor interface.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>

#include "gp/gaussian_process.h"
#include "gp/kernel.h"
#include "gp/predictor.h"
#include "gp/training.h"

namespace rockex::gp {

using OutputHyperparameters = std::array<GpHyperparameters, kOutputDim>;

class RockMotionModel final : public BatchPredictor {
 public:
  // Conditions the three GPs on inputs (N x 8) and outputs (N x 3) with
  // raw-unit hyperparameters. Throws std::invalid_argument on wrong sizes,
  // non-finite data or invalid hyperparameters; returns nullptr with
  // `*error` set when a covariance cannot be factorised (cholesky.h).
  static std::unique_ptr<RockMotionModel> Create(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                                 const OutputHyperparameters& hyperparameters, std::string* error);

  // BatchPredictor: mean and predictive variance (n x 3) for the n x 8
  // `inputs`; with want_gradient also n x 24 input gradients. Bad input
  // (wrong width, n = 0, non-finite) is a !ok status, not an exception.
  // Thread-safe (const underneath): several threads may predict at once.
  PredictStatus Predict(const Eigen::MatrixXd& inputs, bool want_gradient, BatchPrediction& out) override;
  PredictStatus PredictBatch(const Eigen::MatrixXd& inputs, bool want_gradient, BatchPrediction& out) const;

  const Eigen::MatrixXd& training_inputs() const { return inputs_; }    // N x 8
  const Eigen::MatrixXd& training_outputs() const { return outputs_; }  // N x 3
  Eigen::Index training_size() const { return inputs_.rows(); }
  const GpHyperparameters& hyperparameters(int output) const;  // output in [0, 3); throws std::out_of_range
  const GaussianProcess& output_gp(int output) const;           // likewise
  // Fits and installs every output's variance calibration
  // (gaussian_process.h: VarianceCalibration). Not thread-safe with Predict.
  std::array<VarianceCalibrationFit, kOutputDim> CalibrateVariances();
  // Installs (or, with empty scores, removes) one output's calibration;
  // throws as GaussianProcess::SetVarianceCalibration or std::out_of_range.
  void SetVarianceCalibration(int output, VarianceCalibration calibration);
  bool variance_calibrated() const { return gps_[0]->variance_calibration().enabled(); }
  Eigen::VectorXd input_min() const { return inputs_.colwise().minCoeff().transpose(); }  // 8, training range
  Eigen::VectorXd input_max() const { return inputs_.colwise().maxCoeff().transpose(); }

 private:
  RockMotionModel() = default;
  Eigen::MatrixXd inputs_;
  Eigen::MatrixXd outputs_;
  std::array<std::optional<GaussianProcess>, kOutputDim> gps_;
};

struct RockMotionFitResult {
  bool ok = false;
  std::string error;
  std::array<GpFitResult, kOutputDim> outputs;  // per output: hyperparameters, NLL, ...
  std::unique_ptr<RockMotionModel> model;       // when ok
};

// Fits the three GPs independently (training.h) and conditions the model.
// output_progress(j, p) is called after each restart of output j. Seeds
// differ per output (options.seed + j). Throws as FitGaussianProcess.
RockMotionFitResult FitRockMotionModel(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                       const FitOptions& options,
                                       const std::function<void(int output, const FitProgress&)>& output_progress = {});

}  // namespace rockex::gp
