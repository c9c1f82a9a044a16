// Three-output GP model (see rock_motion_model.h).
#include "gp/rock_motion_model.h"

#include <stdexcept>

namespace rockex::gp {

std::unique_ptr<RockMotionModel> RockMotionModel::Create(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                                         const OutputHyperparameters& hyperparameters,
                                                         std::string* error) {
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows() ||
      inputs.rows() == 0) {
    throw std::invalid_argument("RockMotionModel: need N x 8 inputs and N x 3 outputs with N >= 1");
  }
  std::unique_ptr<RockMotionModel> model(new RockMotionModel());
  model->inputs_ = inputs;
  model->outputs_ = outputs;
  for (int j = 0; j < kOutputDim; ++j) {
    std::string why;
    model->gps_[static_cast<std::size_t>(j)] =
        GaussianProcess::Create(inputs, outputs.col(j), hyperparameters[static_cast<std::size_t>(j)], &why);
    if (!model->gps_[static_cast<std::size_t>(j)]) {
      if (error != nullptr) *error = "output " + std::string(kOutputNames[static_cast<std::size_t>(j)]) + ": " + why;
      return nullptr;
    }
  }
  return model;
}

PredictStatus RockMotionModel::Predict(const Eigen::MatrixXd& inputs, bool want_gradient, BatchPrediction& out) {
  return PredictBatch(inputs, want_gradient, out);
}

PredictStatus RockMotionModel::PredictBatch(const Eigen::MatrixXd& inputs, bool want_gradient,
                                            BatchPrediction& out) const {
  if (inputs.cols() != kInputDim || inputs.rows() == 0) {
    return {false, "inputs must be n x 8 with n >= 1, got " + std::to_string(inputs.rows()) + " x " +
                       std::to_string(inputs.cols())};
  }
  if (!inputs.allFinite()) return {false, "inputs contain NaN or infinity"};
  const Eigen::Index n = inputs.rows();
  out.mean.resize(n, kOutputDim);
  out.variance.resize(n, kOutputDim);
  if (want_gradient) {
    out.mean_gradient.resize(n, kOutputDim * kInputDim);
    out.variance_gradient.resize(n, kOutputDim * kInputDim);
  } else {
    out.mean_gradient.resize(0, 0);
    out.variance_gradient.resize(0, 0);
  }
  GpPrediction p;
  for (int j = 0; j < kOutputDim; ++j) {
    gps_[static_cast<std::size_t>(j)]->Predict(inputs, want_gradient, p);
    out.mean.col(j) = p.mean;
    out.variance.col(j) = p.variance;
    if (want_gradient) {
      out.mean_gradient.middleCols(j * kInputDim, kInputDim) = p.mean_gradient;
      out.variance_gradient.middleCols(j * kInputDim, kInputDim) = p.variance_gradient;
    }
  }
  return {};
}

const GpHyperparameters& RockMotionModel::hyperparameters(int output) const { return output_gp(output).hyperparameters(); }

const GaussianProcess& RockMotionModel::output_gp(int output) const {
  if (output < 0 || output >= kOutputDim) throw std::out_of_range("RockMotionModel: output index out of range");
  return *gps_[static_cast<std::size_t>(output)];
}

std::array<VarianceCalibrationFit, kOutputDim> RockMotionModel::CalibrateVariances() {
  std::array<VarianceCalibrationFit, kOutputDim> fits;
  for (int j = 0; j < kOutputDim; ++j) {
    auto& gp = *gps_[static_cast<std::size_t>(j)];
    fits[static_cast<std::size_t>(j)] = gp.FitVarianceCalibration();
    gp.SetVarianceCalibration(fits[static_cast<std::size_t>(j)].calibration);
  }
  return fits;
}

void RockMotionModel::SetVarianceCalibration(int output, VarianceCalibration calibration) {
  if (output < 0 || output >= kOutputDim) throw std::out_of_range("RockMotionModel: output index out of range");
  gps_[static_cast<std::size_t>(output)]->SetVarianceCalibration(std::move(calibration));
}

RockMotionFitResult FitRockMotionModel(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                       const FitOptions& options,
                                       const std::function<void(int output, const FitProgress&)>& output_progress) {
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows()) {
    throw std::invalid_argument("FitRockMotionModel: need N x 8 inputs and N x 3 outputs");
  }
  RockMotionFitResult result;
  OutputHyperparameters hyperparameters;
  for (int j = 0; j < kOutputDim; ++j) {
    FitOptions o = options;
    o.seed = options.seed + static_cast<std::uint64_t>(j);
    FitProgressFn progress;
    if (output_progress) progress = [&output_progress, j](const FitProgress& p) { output_progress(j, p); };
    auto& r = result.outputs[static_cast<std::size_t>(j)];
    r = FitGaussianProcess(inputs, outputs.col(j), o, progress);
    if (!r.ok) {
      result.error = "output " + std::string(kOutputNames[static_cast<std::size_t>(j)]) + ": " + r.error;
      return result;
    }
    hyperparameters[static_cast<std::size_t>(j)] = r.hyperparameters;
  }
  result.model = RockMotionModel::Create(inputs, outputs, hyperparameters, &result.error);
  result.ok = result.model != nullptr;
  return result;
}

}  // namespace rockex::gp
