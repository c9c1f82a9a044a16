// Model file save/load (see model_file.h).
#include "gp/model_file.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gp/fnv1a.h"
#include "model_file.pb.h"
#include "util/quote.h"

namespace rockex::gp {
namespace {

constexpr const char* kMagic = "rockex-gp-model";
constexpr const char* kKernelName = "ard_squared_exponential";

void Require(bool condition, const std::string& what) {
  if (!condition) throw ModelFileError(what);
}

bool AllFinite(const google::protobuf::RepeatedField<double>& v) {
  for (const double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

std::string SerializeModel(const RockMotionModel& model, const ModelProvenance& provenance) {
  rockex::model::ModelBody body;
  const Eigen::Index n = model.training_size();
  body.set_input_dim(kInputDim);
  body.set_training_size(static_cast<std::uint32_t>(n));
  const Eigen::MatrixXd& x = model.training_inputs();
  body.mutable_training_inputs()->Reserve(static_cast<int>(n * kInputDim));
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < kInputDim; ++d) body.add_training_inputs(x(i, d));
  }
  for (int j = 0; j < kOutputDim; ++j) {
    const GpHyperparameters& h = model.hyperparameters(j);
    auto* out = body.add_outputs();
    out->set_name(std::string(kOutputNames[static_cast<std::size_t>(j)]));
    out->set_signal_variance(h.signal_variance);
    out->set_noise_variance(h.noise_variance);
    for (int d = 0; d < kInputDim; ++d) out->add_length_scales(h.length_scales[d]);
    out->set_prior_mean(h.prior_mean);
    out->set_nll(provenance.nll[static_cast<std::size_t>(j)]);
    for (Eigen::Index i = 0; i < n; ++i) out->add_training_outputs(model.training_outputs()(i, j));
    if (model.kind() == ModelKind::kSparseVariational) {
      const Eigen::MatrixXd& z = model.sparse_output_gp(j).inducing_inputs();
      out->set_inducing_size(static_cast<std::uint32_t>(z.rows()));
      out->mutable_inducing_inputs()->Reserve(static_cast<int>(z.size()));
      for (Eigen::Index i = 0; i < z.rows(); ++i) {
        for (int d = 0; d < kInputDim; ++d) out->add_inducing_inputs(z(i, d));
      }
      continue;
    }
    const VarianceCalibration& cal = model.output_gp(j).variance_calibration();
    if (cal.enabled()) {
      for (Eigen::Index i = 0; i < n; ++i) out->add_calibration_scores(cal.scores[i]);
      out->set_calibration_prior_weight(cal.prior_weight);
      out->set_calibration_bandwidth(cal.bandwidth);
    }
  }
  const Eigen::VectorXd lo = model.input_min(), hi = model.input_max();
  for (int d = 0; d < kInputDim; ++d) {
    auto* r = body.add_input_ranges();
    r->set_name(std::string(kInputNames[static_cast<std::size_t>(d)]));
    r->set_min(lo[d]);
    r->set_max(hi[d]);
  }
  body.set_dataset_hash(provenance.dataset_hash);
  body.set_created_unix_s(provenance.created_unix_s);
  body.set_tool_version(provenance.tool_version);
  body.set_kernel(kKernelName);
  const bool sparse = model.kind() == ModelKind::kSparseVariational;
  if (sparse) body.set_kind(rockex::model::MODEL_KIND_SPARSE_VARIATIONAL);
  const bool has_mean = model.mean_function() != MeanFunction::kZero;
  if (has_mean) body.set_mean_function(rockex::model::MEAN_FUNCTION_BUCKET_KINEMATIC);

  rockex::model::ModelFile file;
  file.set_magic(kMagic);
  file.set_format_version(has_mean ? kMeanFunctionModelFormatVersion
                                   : (sparse ? kSparseModelFormatVersion : kModelFormatVersion));
  std::string body_bytes;
  if (!body.SerializeToString(&body_bytes)) throw ModelFileError("cannot serialise the model");
  file.set_body_fnv1a64(Fnv1a64(body_bytes));
  file.set_body(std::move(body_bytes));
  std::string bytes;
  if (!file.SerializeToString(&bytes)) throw ModelFileError("cannot serialise the model");
  return bytes;
}

void SaveModelFile(const std::string& path, const RockMotionModel& model, const ModelProvenance& provenance) {
  const std::string bytes = SerializeModel(model, provenance);
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw ModelFileError("cannot write model file " + tmp);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) throw ModelFileError("cannot write model file " + tmp);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw ModelFileError("cannot write model file " + path);
  }
}

LoadedModel ParseModel(std::string_view bytes) {
  rockex::model::ModelFile file;
  Require(!bytes.empty(), "model file is empty");
  Require(file.ParseFromArray(bytes.data(), static_cast<int>(bytes.size())),
          "model file is not a rockex model (protobuf parse failed: truncated or corrupt)");
  Require(file.magic() == kMagic, "model file is not a rockex model (bad magic)");
  Require(file.format_version() >= kModelFormatVersion && file.format_version() <= kMeanFunctionModelFormatVersion,
          "model file format version " + std::to_string(file.format_version()) + " is not supported (expected " +
              std::to_string(kModelFormatVersion) + " to " + std::to_string(kMeanFunctionModelFormatVersion) + ")");
  Require(Fnv1a64(file.body()) == file.body_fnv1a64(), "model file is corrupt (checksum mismatch)");
  rockex::model::ModelBody body;
  Require(body.ParseFromString(file.body()), "model file is corrupt (body does not parse)");

  Require(body.kind() == rockex::model::MODEL_KIND_EXACT || body.kind() == rockex::model::MODEL_KIND_SPARSE_VARIATIONAL,
          "model file kind " + std::to_string(static_cast<int>(body.kind())) + " is not supported");
  const bool sparse = body.kind() == rockex::model::MODEL_KIND_SPARSE_VARIATIONAL;
  Require(!sparse || file.format_version() >= kSparseModelFormatVersion,
          "model file of format version 1 says it holds a sparse model (format 1 is exact only)");
  Require(body.mean_function() == rockex::model::MEAN_FUNCTION_ZERO ||
              body.mean_function() == rockex::model::MEAN_FUNCTION_BUCKET_KINEMATIC,
          "model file mean function " + std::to_string(static_cast<int>(body.mean_function())) + " is not supported");
  const MeanFunction mean = body.mean_function() == rockex::model::MEAN_FUNCTION_BUCKET_KINEMATIC
                                ? MeanFunction::kBucketKinematic
                                : MeanFunction::kZero;
  Require(mean == MeanFunction::kZero || file.format_version() >= kMeanFunctionModelFormatVersion,
          "model file of format version " + std::to_string(file.format_version()) +
              " says it has a mean function (format 3 and later only)");
  Require(body.kernel() == kKernelName,
          "model file kernel " + util::QuotePrefix(body.kernel()) + " is not supported");
  Require(body.input_dim() == kInputDim, "model file has input_dim " + std::to_string(body.input_dim()) + ", expected 8");
  const auto n = static_cast<Eigen::Index>(body.training_size());
  Require(n >= 1, "model file has no training data");
  Require(body.training_inputs_size() == n * kInputDim, "model file training inputs have the wrong size");
  Require(AllFinite(body.training_inputs()), "model file training inputs are not finite");
  Require(body.outputs_size() == kOutputDim, "model file must have 3 outputs");
  Require(body.input_ranges_size() == kInputDim, "model file must have 8 input ranges");

  Eigen::MatrixXd x(n, kInputDim);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int d = 0; d < kInputDim; ++d) x(i, d) = body.training_inputs(static_cast<int>(i * kInputDim + d));
  }
  Eigen::MatrixXd y(n, kOutputDim);
  OutputHyperparameters hyp;
  LoadedModel loaded;
  for (int j = 0; j < kOutputDim; ++j) {
    const auto& o = body.outputs(j);
    const std::string name(kOutputNames[static_cast<std::size_t>(j)]);
    Require(o.name() == name,
            "model file output " + std::to_string(j) + " is " + util::QuotePrefix(o.name()) + ", expected " + name);
    Require(o.training_outputs_size() == n, "model file output " + name + " has the wrong number of training outputs");
    Require(AllFinite(o.training_outputs()), "model file output " + name + " has non-finite training outputs");
    Require(o.length_scales_size() == kInputDim, "model file output " + name + " must have 8 length scales");
    auto& h = hyp[static_cast<std::size_t>(j)];
    h.signal_variance = o.signal_variance();
    h.noise_variance = o.noise_variance();
    h.prior_mean = o.prior_mean();
    h.length_scales.resize(kInputDim);
    for (int d = 0; d < kInputDim; ++d) h.length_scales[d] = o.length_scales(d);
    try {
      ValidateHyperparameters(h, kInputDim);
    } catch (const std::invalid_argument& e) {
      throw ModelFileError("model file output " + name + ": " + e.what());
    }
    for (Eigen::Index i = 0; i < n; ++i) y(i, j) = o.training_outputs(static_cast<int>(i));
    loaded.provenance.nll[static_cast<std::size_t>(j)] = o.nll();
  }
  loaded.input_min.resize(kInputDim);
  loaded.input_max.resize(kInputDim);
  for (int d = 0; d < kInputDim; ++d) {
    const auto& r = body.input_ranges(d);
    Require(std::isfinite(r.min()) && std::isfinite(r.max()) && r.min() <= r.max(),
            "model file input range " + std::to_string(d) + " is invalid");
    loaded.input_min[d] = r.min();
    loaded.input_max[d] = r.max();
  }
  OutputInducingInputs inducing;
  for (int j = 0; j < kOutputDim && sparse; ++j) {
    const auto& o = body.outputs(j);
    const std::string name(kOutputNames[static_cast<std::size_t>(j)]);
    const auto m = static_cast<Eigen::Index>(o.inducing_size());
    Require(m >= 1, "model file output " + name + " is sparse but has no inducing inputs");
    // Also bounds Kuu (M^2 doubles) by what an exact model of the same rows would need.
    Require(m <= n, "model file output " + name + " has " + std::to_string(m) + " inducing inputs, more than its " +
                        std::to_string(n) + " training rows");
    Require(o.inducing_inputs_size() == m * kInputDim,
            "model file output " + name + " inducing inputs have the wrong size");
    Require(AllFinite(o.inducing_inputs()), "model file output " + name + " inducing inputs are not finite");
    Require(o.calibration_scores_size() == 0, "model file output " + name + ": a sparse model has no variance calibration");
    Eigen::MatrixXd& z = inducing[static_cast<std::size_t>(j)];
    z.resize(m, kInputDim);
    for (Eigen::Index i = 0; i < m; ++i) {
      for (int d = 0; d < kInputDim; ++d) z(i, d) = o.inducing_inputs(static_cast<int>(i * kInputDim + d));
    }
  }
  for (int j = 0; j < kOutputDim && !sparse; ++j) {
    Require(body.outputs(j).inducing_size() == 0 && body.outputs(j).inducing_inputs_size() == 0,
            "model file output " + std::string(kOutputNames[static_cast<std::size_t>(j)]) +
                " is exact but has inducing inputs");
  }
  std::string error;
  loaded.model = sparse ? RockMotionModel::CreateSparse(x, y, hyp, inducing, &error, mean)
                        : RockMotionModel::Create(x, y, hyp, &error, mean);
  Require(loaded.model != nullptr, "model file covariance does not factorise: " + error);
  int calibrated = 0;
  for (int j = 0; j < kOutputDim; ++j) {
    const auto& o = body.outputs(j);
    if (o.calibration_scores_size() == 0) continue;
    const std::string name(kOutputNames[static_cast<std::size_t>(j)]);
    Require(o.calibration_scores_size() == n, "model file output " + name + " has the wrong number of calibration scores");
    VarianceCalibration cal;
    cal.scores.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) cal.scores[i] = o.calibration_scores(static_cast<int>(i));
    cal.prior_weight = o.calibration_prior_weight();
    cal.bandwidth = o.calibration_bandwidth();
    try {
      loaded.model->SetVarianceCalibration(j, std::move(cal));
    } catch (const std::invalid_argument& e) {
      throw ModelFileError("model file output " + name + ": " + e.what());
    }
    ++calibrated;
  }
  Require(calibrated == 0 || calibrated == kOutputDim, "model file has a variance calibration for some outputs only");
  loaded.provenance.dataset_hash = body.dataset_hash();
  loaded.provenance.created_unix_s = body.created_unix_s();
  loaded.provenance.tool_version = body.tool_version();
  loaded.format_version = file.format_version();
  loaded.file_hash = Fnv1a64Hex(bytes);
  return loaded;
}

LoadedModel LoadModelFile(const std::string& path) {
  // An ifstream opens a directory and reads it as empty ("model file is empty").
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw ModelFileError(path + ": is a directory, not a model file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw ModelFileError("cannot open model file " + path);
  std::ostringstream ss;
  ss << f.rdbuf();
  if (f.bad()) throw ModelFileError("cannot read model file " + path);
  try {
    return ParseModel(ss.str());
  } catch (const ModelFileError& e) {
    throw ModelFileError(path + ": " + e.what());
  }
}

}  // namespace rockex::gp
