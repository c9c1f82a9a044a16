// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex train`: fit the three-output GP rock-motion model to a dataset CSV
// and write the model file.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <numeric>
#include <random>

#include "cli/command.h"
#include "gp/model_file.h"
#include "gp/rock_motion_model.h"
#include "rig/dataset.h"

namespace {

struct TrainArgs {
  std::string data;
  std::string out;
  int restarts = 3;
  std::uint64_t seed = 1;
  int max_points = 0;
  int max_evaluations = 200;
  bool calibrate_variance = false;
};

int RunTrain(const TrainArgs& a) {
  using namespace rockex;
  rig::Dataset data = rig::ReadDataset(a.data, 2);
  Eigen::MatrixXd x = data.inputs, y = data.outputs;
  if (a.max_points > 0 && data.size() > a.max_points) {
    std::vector<Eigen::Index> idx(static_cast<std::size_t>(data.size()));
    std::iota(idx.begin(), idx.end(), 0);
    std::mt19937_64 rng(a.seed);
    std::shuffle(idx.begin(), idx.end(), rng);
    idx.resize(static_cast<std::size_t>(a.max_points));
    std::sort(idx.begin(), idx.end());
    x = data.inputs(idx, Eigen::all);
    y = data.outputs(idx, Eigen::all);
  }
  std::cerr << "train: " << x.rows() << " of " << data.size() << " rows from " << a.data << " (" << data.content_hash
            << "), " << a.restarts << " restart(s) per output\n";

  gp::FitOptions options;
  options.restarts = a.restarts;
  options.seed = a.seed;
  options.max_evaluations = a.max_evaluations;
  auto t0 = std::chrono::steady_clock::now();
  auto progress = [&t0](int output, const gp::FitProgress& p) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[256];
    if (p.ok) {
      std::snprintf(line, sizeof line, "train: %-8s restart %d/%d: NLL %.6g (best %.6g), %d evaluations, %.1f s",
                    std::string(gp::kOutputNames[static_cast<std::size_t>(output)]).c_str(), p.restart + 1, p.restarts,
                    p.nll, p.best_nll, p.evaluations, s);
    } else {
      std::snprintf(line, sizeof line, "train: %-8s restart %d/%d: failed (covariance not factorisable), %.1f s",
                    std::string(gp::kOutputNames[static_cast<std::size_t>(output)]).c_str(), p.restart + 1, p.restarts,
                    s);
    }
    std::cerr << line << "\n";
  };
  const gp::RockMotionFitResult fit = gp::FitRockMotionModel(x, y, options, progress);
  if (!fit.ok) throw std::runtime_error("training failed: " + fit.error);
  if (a.calibrate_variance) {
    std::cerr << "train: fitting the local variance calibration (leave-one-out residuals)\n";
    const auto fits = fit.model->CalibrateVariances();
    for (int j = 0; j < gp::kOutputDim; ++j) {
      const auto& f = fits[static_cast<std::size_t>(j)];
      const Eigen::VectorXd& z2 = f.calibration.scores;
      std::printf("%-8s variance calibration: prior weight c %.3g, bandwidth h %.3g; LOO z^2 mean %.3f, max %.1f; "
                  "LOO log likelihood %.1f (uncalibrated %.1f)\n",
                  std::string(gp::kOutputNames[static_cast<std::size_t>(j)]).c_str(), f.calibration.prior_weight,
                  f.calibration.bandwidth,
                  z2.mean(), z2.maxCoeff(), f.loo_log_likelihood, f.uncalibrated_log_likelihood);
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  gp::ModelProvenance provenance;
  provenance.dataset_hash = data.content_hash;
  provenance.created_unix_s = static_cast<std::int64_t>(std::time(nullptr));
  provenance.tool_version = ROCKEX_VERSION;
  for (int j = 0; j < gp::kOutputDim; ++j) provenance.nll[static_cast<std::size_t>(j)] = fit.outputs[static_cast<std::size_t>(j)].nll;
  gp::SaveModelFile(a.out, *fit.model, provenance);

  std::printf("trained on %lld points in %.1f s; model written to %s\n", static_cast<long long>(x.rows()), seconds,
              a.out.c_str());
  for (int j = 0; j < gp::kOutputDim; ++j) {
    const auto& r = fit.outputs[static_cast<std::size_t>(j)];
    const auto& h = r.hyperparameters;
    std::printf("%-8s NLL %.6g  signal_variance %.6g  noise_variance %.6g  prior_mean %.6g\n",
                std::string(gp::kOutputNames[static_cast<std::size_t>(j)]).c_str(), r.nll, h.signal_variance,
                h.noise_variance, h.prior_mean);
    std::printf("         length scales:");
    for (int d = 0; d < gp::kInputDim; ++d) {
      std::printf(" %s=%.4g", std::string(gp::kInputNames[static_cast<std::size_t>(d)]).c_str(), h.length_scales[d]);
    }
    std::printf("\n");
  }
  return 0;
}

const rockex::cli::Registrar kTrain{
    "train", "fit the GP rock-motion model to a dataset CSV and write a model file",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<TrainArgs>();
      sub.add_option("--data", args->data, "dataset CSV")->required();
      sub.add_option("--out", args->out, "model file to write")->required();
      sub.add_option("--restarts", args->restarts, "optimiser restarts per output")
          ->check(CLI::Range(1, 1000))
          ->capture_default_str();
      sub.add_option("--seed", args->seed, "seed of the random restarts and subsampling")->capture_default_str();
      sub.add_option("--max-points", args->max_points, "use at most this many (randomly chosen) rows; 0: all")
          ->check(CLI::Range(0, 1000000))
          ->capture_default_str();
      sub.add_flag("--calibrate-variance", args->calibrate_variance,
                   "scale the predictive variance by the local mean of the squared standardised leave-one-out "
                   "residuals (a heteroscedastic correction; the mean is unchanged)");
      sub.add_option("--max-evaluations", args->max_evaluations, "NLL evaluations per restart")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      return [args] { return RunTrain(*args); };
    }};

}  // namespace
