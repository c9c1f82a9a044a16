// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex model-info`: what a model file holds, as text or JSON.
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "gp/model_file.h"

namespace {

struct InfoArgs {
  std::string model;
  bool json = false;
};

nlohmann::ordered_json Describe(const rockex::gp::LoadedModel& m) {
  using namespace rockex::gp;
  nlohmann::ordered_json j;
  j["format_version"] = m.format_version;
  j["file_hash"] = m.file_hash;
  j["dataset_hash"] = m.provenance.dataset_hash;
  j["created_unix_s"] = m.provenance.created_unix_s;
  j["tool_version"] = m.provenance.tool_version;
  j["kernel"] = "ard_squared_exponential";
  j["kind"] = ModelKindName(m.model->kind());
  j["mean_function"] = MeanFunctionName(m.model->mean_function());
  j["training_size"] = m.model->training_size();
  nlohmann::ordered_json ranges = nlohmann::ordered_json::object();
  for (int d = 0; d < kInputDim; ++d) {
    ranges[std::string(kInputNames[static_cast<std::size_t>(d)])] = {{"min", m.input_min[d]}, {"max", m.input_max[d]}};
  }
  j["input_ranges"] = ranges;
  nlohmann::ordered_json outputs = nlohmann::ordered_json::array();
  const bool sparse = m.model->kind() == ModelKind::kSparseVariational;
  for (int o = 0; o < kOutputDim; ++o) {
    const GpHyperparameters& h = m.model->hyperparameters(o);
    nlohmann::ordered_json out;
    out["name"] = std::string(kOutputNames[static_cast<std::size_t>(o)]);
    out["signal_variance"] = h.signal_variance;
    out["noise_variance"] = h.noise_variance;
    out["prior_mean"] = h.prior_mean;
    nlohmann::ordered_json ls = nlohmann::ordered_json::object();
    for (int d = 0; d < kInputDim; ++d) ls[std::string(kInputNames[static_cast<std::size_t>(d)])] = h.length_scales[d];
    out["length_scales"] = ls;
    if (sparse) {
      out["jitter"] = m.model->jitter(o);
      // The bound as the model computes it now, and the fit's objective as written.
      out["inducing_size"] = m.model->sparse_output_gp(o).inducing_size();
      out["bound"] = m.model->sparse_output_gp(o).bound();
      out["state_bytes"] = m.model->sparse_output_gp(o).state_bytes();  // what a served output holds
      out["fit_bound"] = -m.provenance.nll[static_cast<std::size_t>(o)];
      outputs.push_back(out);
      continue;
    }
    out["nll"] = m.provenance.nll[static_cast<std::size_t>(o)];
    out["jitter"] = m.model->jitter(o);
    const VarianceCalibration& cal = m.model->output_gp(o).variance_calibration();
    if (cal.enabled()) {
      out["variance_calibration"] = {{"prior_weight", cal.prior_weight},
                                     {"bandwidth", cal.bandwidth},
                                     {"mean_score", cal.scores.mean()},
                                     {"max_score", cal.scores.maxCoeff()}};
    } else {
      out["variance_calibration"] = nullptr;
    }
    outputs.push_back(out);
  }
  j["outputs"] = outputs;
  return j;
}

int RunInfo(const InfoArgs& a) {
  using namespace rockex::gp;
  const LoadedModel m = LoadModelFile(a.model);
  if (a.json) {
    std::cout << Describe(m).dump(2) << "\n";
    return 0;
  }
  std::printf("model %s (format %u, %s)\n", a.model.c_str(), m.format_version, m.file_hash.c_str());
  std::printf("dataset %s, written by rockex %s at unix time %lld\n", m.provenance.dataset_hash.c_str(),
              m.provenance.tool_version.c_str(), static_cast<long long>(m.provenance.created_unix_s));
  const bool sparse = m.model->kind() == ModelKind::kSparseVariational;
  std::printf("kernel ARD squared exponential (eq. 10), raw units; %s GP, training size %lld, mean function %s\n",
              sparse ? "sparse variational (Titsias' collapsed bound)" : "exact",
              static_cast<long long>(m.model->training_size()), MeanFunctionName(m.model->mean_function()));
  std::printf("%-9s %12s %12s\n", "input", "min", "max");
  for (int d = 0; d < kInputDim; ++d) {
    std::printf("%-9s %12.6g %12.6g\n", std::string(kInputNames[static_cast<std::size_t>(d)]).c_str(), m.input_min[d],
                m.input_max[d]);
  }
  for (int o = 0; o < kOutputDim; ++o) {
    const GpHyperparameters& h = m.model->hyperparameters(o);
    if (sparse) {
      const SparseGaussianProcess& gp = m.model->sparse_output_gp(o);
      std::printf("\noutput %s: M %lld inducing inputs, bound %.6g nats (at the fit %.6g), signal_variance %.6g, "
                  "noise_variance %.6g, prior_mean %.6g\n",
                  std::string(kOutputNames[static_cast<std::size_t>(o)]).c_str(),
                  static_cast<long long>(gp.inducing_size()), gp.bound(), -m.provenance.nll[static_cast<std::size_t>(o)],
                  h.signal_variance, h.noise_variance, h.prior_mean);
    } else {
      std::printf("\noutput %s: NLL %.6g, signal_variance %.6g, noise_variance %.6g, prior_mean %.6g\n",
                  std::string(kOutputNames[static_cast<std::size_t>(o)]).c_str(),
                  m.provenance.nll[static_cast<std::size_t>(o)], h.signal_variance, h.noise_variance, h.prior_mean);
    }
    std::printf("  length scales:");
    for (int d = 0; d < kInputDim; ++d) {
      std::printf(" %s=%.6g", std::string(kInputNames[static_cast<std::size_t>(d)]).c_str(), h.length_scales[d]);
    }
    std::printf("\n");
    if (sparse) continue;
    const VarianceCalibration& cal = m.model->output_gp(o).variance_calibration();
    if (cal.enabled()) {
      std::printf("  variance calibration: prior weight c %.6g, bandwidth h %.6g, LOO z^2 mean %.4g, max %.4g "
                  "(variance x (c + sum w z^2) / (c + sum w), w = (k / signal_variance)^(1/h^2))\n",
                  cal.prior_weight, cal.bandwidth, cal.scores.mean(), cal.scores.maxCoeff());
    }
  }
  return 0;
}

const rockex::cli::Registrar kModelInfo{
    "model-info", "show a model file's kind, hyperparameters, training size and NLL (or, sparse, M and the bound)",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<InfoArgs>();
      sub.add_option("--model", args->model, "model file")->required();
      sub.add_flag("--json", args->json, "print JSON");
      return [args] { return RunInfo(*args); };
    }};

}  // namespace
