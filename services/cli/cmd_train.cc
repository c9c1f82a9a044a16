// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex train`: fit the three-output GP rock-motion model (exact, or
// sparse with --sparse) to a dataset CSV and write the model file.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <numeric>
#include <random>
#include <string>
#include <thread>

#include "cli/command.h"
#include "gp/model_file.h"
#include "gp/rock_motion_model.h"
#include "rig/dataset.h"
#include "util/cli.h"

namespace {

struct TrainArgs {
  std::string data;
  std::string out;
  int restarts = 3;
  std::uint64_t seed = 1;
  int max_points = 0;
  int max_evaluations = 200;
  bool calibrate_variance = false;
  long sparse = -1;  // -1: exact; 0: sparse with M = gp::DefaultInducingSize(N); M > 0: sparse with M
  std::string mean = "zero";  // gp::MeanFunctionName
  long restart_rows = 4000;   // sparse: restarts on this many rows, the best refined on all (0: all rows)
  int refine_evaluations = 100;
  int threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 3u));  // sparse: outputs at once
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
  const gp::MeanFunction mean = *gp::ParseMeanFunction(a.mean);  // checked by the option
  std::cerr << "train: " << x.rows() << " of " << data.size() << " rows from " << a.data << " (" << data.content_hash
            << "), " << a.restarts << " restart(s) per output, mean function " << a.mean << "\n";

  gp::FitOptions options;
  options.restarts = a.restarts;
  options.seed = a.seed;
  options.max_evaluations = a.max_evaluations;
  auto t0 = std::chrono::steady_clock::now();
  const bool sparse = a.sparse >= 0;
  const char* objective_name = sparse ? "-bound" : "NLL";  // what the fit minimises
  auto progress = [&t0, objective_name](int output, const gp::FitProgress& p) {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    char line[256];
    if (p.ok) {
      std::snprintf(line, sizeof line, "train: %-8s restart %d/%d: %s %.6g (best %.6g), %d evaluations, %.1f s",
                    std::string(gp::kOutputNames[static_cast<std::size_t>(output)]).c_str(), p.restart + 1, p.restarts,
                    objective_name,
                    p.nll, p.best_nll, p.evaluations, s);
    } else {
      std::snprintf(line, sizeof line, "train: %-8s restart %d/%d: failed (covariance not factorisable), %.1f s",
                    std::string(gp::kOutputNames[static_cast<std::size_t>(output)]).c_str(), p.restart + 1, p.restarts,
                    s);
    }
    std::cerr << (std::string(line) + "\n");  // one write: outputs may be fitted on several threads
  };
  if (sparse && a.calibrate_variance) throw std::runtime_error("--calibrate-variance is for exact models, not --sparse");
  std::unique_ptr<gp::RockMotionModel> model;
  std::array<double, gp::kOutputDim> objective{};  // NLL (exact) or -F (sparse) per output
  if (sparse) {
    gp::SparseFitOptions sparse_options;
    sparse_options.fit = options;
    sparse_options.inducing_size = a.sparse > 0 ? a.sparse : gp::DefaultInducingSize(x.rows());
    if (sparse_options.inducing_size > x.rows()) {
      throw std::runtime_error("--sparse " + std::to_string(sparse_options.inducing_size) + " is more inducing inputs than the " +
                               std::to_string(x.rows()) + " training rows");
    }
    sparse_options.restart_rows = a.restart_rows;
    sparse_options.refine_evaluations = a.refine_evaluations;
    sparse_options.threads = a.threads;
    std::cerr << "train: sparse variational GP, M = " << sparse_options.inducing_size << " inducing inputs per output"
              << (a.sparse == 0 ? " (chosen from N)" : "") << ", " << a.threads << " output(s) at once\n";
    if (a.restart_rows > 0 && x.rows() > a.restart_rows && sparse_options.inducing_size <= a.restart_rows) {
      std::cerr << "train: restarts on " << a.restart_rows << " random rows of " << x.rows()
                << ", the best refined on all rows for " << a.refine_evaluations << " evaluations (the last 'restart')\n";
    }
    gp::SparseRockMotionFitResult fit = gp::FitSparseRockMotionModel(x, y, sparse_options, progress, mean);
    if (!fit.ok) throw std::runtime_error("training failed: " + fit.error);
    model = std::move(fit.model);
    for (int j = 0; j < gp::kOutputDim; ++j) objective[static_cast<std::size_t>(j)] = -fit.outputs[static_cast<std::size_t>(j)].bound;
  } else {
    gp::RockMotionFitResult fit = gp::FitRockMotionModel(x, y, options, progress, mean);
    if (!fit.ok) throw std::runtime_error("training failed: " + fit.error);
    model = std::move(fit.model);
    for (int j = 0; j < gp::kOutputDim; ++j) objective[static_cast<std::size_t>(j)] = fit.outputs[static_cast<std::size_t>(j)].nll;
  }
  if (a.calibrate_variance) {
    std::cerr << "train: fitting the local variance calibration (leave-one-out residuals)\n";
    const auto fits = model->CalibrateVariances();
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
  provenance.nll = objective;
  gp::SaveModelFile(a.out, *model, provenance);

  std::printf("trained on %lld points in %.1f s; model written to %s\n", static_cast<long long>(x.rows()), seconds,
              a.out.c_str());
  std::printf("mean function %s\n", gp::MeanFunctionName(mean));
  for (int j = 0; j < gp::kOutputDim; ++j) {
    const auto& h = model->hyperparameters(j);
    const std::string name(gp::kOutputNames[static_cast<std::size_t>(j)]);
    if (sparse) {
      std::printf("%-8s M %lld  bound %.6g  signal_variance %.6g  noise_variance %.6g  prior_mean %.6g\n", name.c_str(),
                  static_cast<long long>(model->sparse_output_gp(j).inducing_size()),
                  -objective[static_cast<std::size_t>(j)], h.signal_variance, h.noise_variance, h.prior_mean);
    } else {
      std::printf("%-8s NLL %.6g  signal_variance %.6g  noise_variance %.6g  prior_mean %.6g\n", name.c_str(),
                  objective[static_cast<std::size_t>(j)], h.signal_variance, h.noise_variance, h.prior_mean);
    }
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
      sub.add_option("--sparse", args->sparse,
                     "fit a sparse variational GP with M inducing inputs per output (Titsias' collapsed bound); "
                     "--sparse alone or --sparse 0: M from N (N/8 within [64, 256])")
          ->expected(0, 1)
          ->default_str("0")
          ->check(rockex::util::NonNegative());
      sub.add_option("--mean", args->mean,
                     "prior mean of the GPs: zero (the paper) or bucket_kinematic (the rock stays put while the "
                     "bucket moves: m = [-dL_b cos phi, -dL_b sin phi, 0]; the GPs learn the rest)")
          ->check(CLI::IsMember({"zero", "bucket_kinematic"}))
          ->capture_default_str();
      sub.add_option("--max-evaluations", args->max_evaluations, "objective evaluations per restart")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      sub.add_option("--restart-rows", args->restart_rows,
                     "sparse, more rows than this: the restarts run on this many random rows and their best is "
                     "refined on all rows (--refine-evaluations); 0: every restart on all rows")
          ->check(CLI::Range(0L, 100000000L))
          ->capture_default_str();
      sub.add_option("--refine-evaluations", args->refine_evaluations,
                     "sparse with --restart-rows: evaluations of the refinement on all rows")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      sub.add_option("--threads", args->threads, "sparse: outputs fitted at once (the model does not depend on it)")
          ->check(CLI::Range(1, 3))
          ->capture_default_str();
      return [args] { return RunTrain(*args); };
    }};

}  // namespace
