// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex predict`: batched offline prediction from a model file.
#include <cstdio>
#include <fstream>

#include "cli/command.h"
#include "gp/model_file.h"
#include "rig/dataset.h"

namespace {

struct PredictArgs {
  std::string model, input, out;
};

int RunPredict(const PredictArgs& a) {
  using namespace rockex;
  const gp::LoadedModel loaded = gp::LoadModelFile(a.model);
  const Eigen::MatrixXd x = rig::ReadInputs(a.input);
  gp::BatchPrediction p;
  const gp::PredictStatus s = loaded.model->PredictBatch(x, false, p);
  if (!s.ok) throw std::runtime_error("prediction failed: " + s.error);
  std::string text = "mean_dx_rb,mean_dz_rb,mean_dtheta_r,var_dx_rb,var_dz_rb,var_dtheta_r\n";
  char buf[32];
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (int c = 0; c < 6; ++c) {
      std::snprintf(buf, sizeof buf, "%.17g", c < 3 ? p.mean(i, c) : p.variance(i, c - 3));
      text += buf;
      text += c < 5 ? ',' : '\n';
    }
  }
  std::ofstream f(a.out, std::ios::binary | std::ios::trunc);
  f << text;
  f.close();
  if (!f) throw std::runtime_error("cannot write " + a.out);
  std::fprintf(stderr, "predict: %lld points written to %s\n", static_cast<long long>(x.rows()), a.out.c_str());
  return 0;
}

const rockex::cli::Registrar kPredict{
    "predict", "predict mean and variance for an input CSV with a model file",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<PredictArgs>();
      sub.add_option("--model", args->model, "model file")->required();
      sub.add_option("--input", args->input, "CSV with the 8 input columns (x_rb,...,dtheta_b)")->required();
      sub.add_option("--out", args->out, "output CSV")->required();
      return [args] { return RunPredict(*args); };
    }};

}  // namespace
