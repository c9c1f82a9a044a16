// Three-output GP model (see rock_motion_model.h).
#include "gp/rock_motion_model.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace rockex::gp {

const char* ModelKindName(ModelKind kind) {
  return kind == ModelKind::kExact ? "exact" : "sparse_variational";
}

void RockMotionModel::CheckShapes(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs) {
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows() ||
      inputs.rows() == 0) {
    throw std::invalid_argument("RockMotionModel: need N x 8 inputs and N x 3 outputs with N >= 1, got " +
                                std::to_string(inputs.rows()) + " x " + std::to_string(inputs.cols()) + " and " +
                                std::to_string(outputs.rows()) + " x " + std::to_string(outputs.cols()));
  }
}

std::unique_ptr<RockMotionModel> RockMotionModel::CreateSparse(const Eigen::MatrixXd& inputs,
                                                               const Eigen::MatrixXd& outputs,
                                                               const OutputHyperparameters& hyperparameters,
                                                               const OutputInducingInputs& inducing,
                                                               std::string* error, MeanFunction mean) {
  CheckShapes(inputs, outputs);
  std::unique_ptr<RockMotionModel> model(new RockMotionModel());
  model->kind_ = ModelKind::kSparseVariational;
  model->mean_ = mean;
  model->inputs_ = inputs;
  model->outputs_ = outputs;
  const Eigen::MatrixXd residuals = outputs - EvaluateMean(mean, inputs);
  for (int j = 0; j < kOutputDim; ++j) {
    const auto k = static_cast<std::size_t>(j);
    if (inducing[k].cols() != kInputDim) {
      throw std::invalid_argument("RockMotionModel: inducing inputs of output " + std::string(kOutputNames[k]) +
                                  " must be M x 8");
    }
    std::string why;
    model->sparse_[k] = SparseGaussianProcess::Create(inputs, residuals.col(j), inducing[k], hyperparameters[k], &why);
    if (!model->sparse_[k]) {
      if (error != nullptr) *error = "output " + std::string(kOutputNames[k]) + ": " + why;
      return nullptr;
    }
  }
  return model;
}

std::unique_ptr<RockMotionModel> RockMotionModel::Create(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                                         const OutputHyperparameters& hyperparameters,
                                                         std::string* error, MeanFunction mean) {
  CheckShapes(inputs, outputs);
  std::unique_ptr<RockMotionModel> model(new RockMotionModel());
  model->mean_ = mean;
  model->inputs_ = inputs;
  model->outputs_ = outputs;
  const Eigen::MatrixXd residuals = outputs - EvaluateMean(mean, inputs);
  for (int j = 0; j < kOutputDim; ++j) {
    std::string why;
    model->gps_[static_cast<std::size_t>(j)] =
        GaussianProcess::Create(inputs, residuals.col(j), hyperparameters[static_cast<std::size_t>(j)], &why);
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
    if (kind_ == ModelKind::kExact) {
      gps_[static_cast<std::size_t>(j)]->Predict(inputs, want_gradient, p);
    } else {
      sparse_[static_cast<std::size_t>(j)]->Predict(inputs, want_gradient, p);
    }
    out.mean.col(j) = p.mean;
    out.variance.col(j) = p.variance;
    if (want_gradient) {
      out.mean_gradient.middleCols(j * kInputDim, kInputDim) = p.mean_gradient;
      out.variance_gradient.middleCols(j * kInputDim, kInputDim) = p.variance_gradient;
    }
  }
  AddMean(mean_, inputs, out.mean, want_gradient ? &out.mean_gradient : nullptr);
  return {};
}

namespace {
std::size_t OutputIndex(int output) {
  if (output < 0 || output >= kOutputDim) throw std::out_of_range("RockMotionModel: output index out of range");
  return static_cast<std::size_t>(output);
}
}  // namespace

const GpHyperparameters& RockMotionModel::hyperparameters(int output) const {
  const std::size_t k = OutputIndex(output);
  return kind_ == ModelKind::kExact ? gps_[k]->hyperparameters() : sparse_[k]->hyperparameters();
}

double RockMotionModel::jitter(int output) const {
  const std::size_t k = OutputIndex(output);
  return kind_ == ModelKind::kExact ? gps_[k]->jitter() : sparse_[k]->jitter();
}

const GaussianProcess& RockMotionModel::output_gp(int output) const {
  const std::size_t k = OutputIndex(output);
  if (kind_ != ModelKind::kExact) throw std::logic_error("RockMotionModel: a sparse model has no exact GP");
  return *gps_[k];
}

const SparseGaussianProcess& RockMotionModel::sparse_output_gp(int output) const {
  const std::size_t k = OutputIndex(output);
  if (kind_ != ModelKind::kSparseVariational) throw std::logic_error("RockMotionModel: an exact model has no sparse GP");
  return *sparse_[k];
}

Eigen::Index RockMotionModel::inducing_size() const {
  Eigen::Index m = 0;
  if (kind_ == ModelKind::kSparseVariational) {
    for (const auto& gp : sparse_) m = std::max(m, gp->inducing_size());
  }
  return m;
}

void RockMotionModel::AddRows(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs) {
  if (kind_ != ModelKind::kSparseVariational) {
    throw std::logic_error("RockMotionModel::AddRows: an exact model is refitted, not updated");
  }
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows()) {
    throw std::invalid_argument("RockMotionModel::AddRows: need K x 8 inputs and K x 3 outputs");
  }
  if (!inputs.allFinite() || !outputs.allFinite()) {
    throw std::invalid_argument("RockMotionModel::AddRows: rows have non-finite values");
  }
  const Eigen::MatrixXd residuals = outputs - EvaluateMean(mean_, inputs);
  for (int j = 0; j < kOutputDim; ++j) {
    sparse_[static_cast<std::size_t>(j)]->AddRows(inputs, residuals.col(j));
    sparse_[static_cast<std::size_t>(j)]->PreparePrediction();  // the fast variance path again, O(M^3 / 3)
  }
  const Eigen::Index n = inputs_.rows();
  inputs_.conservativeResize(n + inputs.rows(), Eigen::NoChange);
  outputs_.conservativeResize(n + inputs.rows(), Eigen::NoChange);
  inputs_.bottomRows(inputs.rows()) = inputs;
  outputs_.bottomRows(inputs.rows()) = outputs;
}

std::array<VarianceCalibrationFit, kOutputDim> RockMotionModel::CalibrateVariances() {
  if (kind_ != ModelKind::kExact) throw std::logic_error("RockMotionModel: variance calibration is for exact models");
  std::array<VarianceCalibrationFit, kOutputDim> fits;
  for (int j = 0; j < kOutputDim; ++j) {
    auto& gp = *gps_[static_cast<std::size_t>(j)];
    fits[static_cast<std::size_t>(j)] = gp.FitVarianceCalibration();
    gp.SetVarianceCalibration(fits[static_cast<std::size_t>(j)].calibration);
  }
  return fits;
}

void RockMotionModel::SetVarianceCalibration(int output, VarianceCalibration calibration) {
  OutputIndex(output);
  if (kind_ != ModelKind::kExact) throw std::logic_error("RockMotionModel: variance calibration is for exact models");
  gps_[static_cast<std::size_t>(output)]->SetVarianceCalibration(std::move(calibration));
}

RockMotionFitResult FitRockMotionModel(const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs,
                                       const FitOptions& options,
                                       const std::function<void(int output, const FitProgress&)>& output_progress,
                                       MeanFunction mean) {
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows()) {
    throw std::invalid_argument("FitRockMotionModel: need N x 8 inputs and N x 3 outputs");
  }
  RockMotionFitResult result;
  OutputHyperparameters hyperparameters;
  const Eigen::MatrixXd residuals = outputs - EvaluateMean(mean, inputs);
  for (int j = 0; j < kOutputDim; ++j) {
    FitOptions o = options;
    o.seed = options.seed + static_cast<std::uint64_t>(j);
    FitProgressFn progress;
    if (output_progress) progress = [&output_progress, j](const FitProgress& p) { output_progress(j, p); };
    auto& r = result.outputs[static_cast<std::size_t>(j)];
    r = FitGaussianProcess(inputs, residuals.col(j), o, progress);
    if (!r.ok) {
      result.error = "output " + std::string(kOutputNames[static_cast<std::size_t>(j)]) + ": " + r.error;
      return result;
    }
    hyperparameters[static_cast<std::size_t>(j)] = r.hyperparameters;
  }
  result.model = RockMotionModel::Create(inputs, outputs, hyperparameters, &result.error, mean);
  result.ok = result.model != nullptr;
  return result;
}

SparseRockMotionFitResult FitSparseRockMotionModel(
    const Eigen::MatrixXd& inputs, const Eigen::MatrixXd& outputs, const SparseFitOptions& options,
    const std::function<void(int output, const FitProgress&)>& output_progress, MeanFunction mean) {
  if (inputs.cols() != kInputDim || outputs.cols() != kOutputDim || inputs.rows() != outputs.rows()) {
    throw std::invalid_argument("FitSparseRockMotionModel: need N x 8 inputs and N x 3 outputs");
  }
  if (options.threads < 1) throw std::invalid_argument("FitSparseRockMotionModel: need threads >= 1");
  SparseRockMotionFitResult result;
  const Eigen::MatrixXd residuals = outputs - EvaluateMean(mean, inputs);
  // Output j on its own seed, independent of the others: the threads only change when it runs.
  std::mutex progress_mutex;
  std::array<std::exception_ptr, kOutputDim> failures;
  auto fit_output = [&](int j) {
    const auto k = static_cast<std::size_t>(j);
    try {
      SparseFitOptions o = options;
      o.fit.seed = options.fit.seed + static_cast<std::uint64_t>(j);
      FitProgressFn progress;
      if (output_progress) {
        progress = [&output_progress, &progress_mutex, j](const FitProgress& p) {
          const std::lock_guard<std::mutex> lock(progress_mutex);
          output_progress(j, p);
        };
      }
      result.outputs[k] = FitSparseGaussianProcess(inputs, residuals.col(j), o, progress);
    } catch (...) {
      failures[k] = std::current_exception();
    }
  };
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int j = next++; j < kOutputDim; j = next++) fit_output(j);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(options.threads, kOutputDim); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& f : failures) {
    if (f) std::rethrow_exception(f);
  }
  OutputHyperparameters hyperparameters;
  OutputInducingInputs inducing;
  for (int j = 0; j < kOutputDim; ++j) {
    const auto k = static_cast<std::size_t>(j);
    const auto& r = result.outputs[k];
    if (!r.ok) {
      result.error = "output " + std::string(kOutputNames[k]) + ": " + r.error;
      return result;
    }
    hyperparameters[k] = r.hyperparameters;
    inducing[k] = r.inducing_inputs;
  }
  result.model = RockMotionModel::CreateSparse(inputs, outputs, hyperparameters, inducing, &result.error, mean);
  result.ok = result.model != nullptr;
  return result;
}

}  // namespace rockex::gp
