// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex eval`: the paper's model evaluation (section VI.A): NMSE (eq. 23)
// and NLPD (eq. 24) per output against training-set size over random
// train/test splits (Fig. 5), and true vs mean rock length (Table I).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <numeric>
#include <random>

#include "cli/command.h"
#include "cli/plot_script.h"
#include "gp/metrics.h"
#include "gp/rock_motion_model.h"
#include "rig/dataset.h"
#include "rig/features.h"

namespace {

namespace fs = std::filesystem;
using rockex::gp::kOutputDim;

struct EvalArgs {
  std::string data, out;
  std::vector<int> sizes;
  int repeats = 25;
  int test_size = 150;
  std::uint64_t seed = 1;
  int restarts = 1;
  int max_evaluations = 200;
  int table_size = 0;
};

// Running mean and standard deviation.
struct Stat {
  std::vector<double> values;
  double mean() const { return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size()); }
  double std_dev() const {
    const double m = mean();
    double s = 0.0;
    for (double v : values) s += (v - m) * (v - m);
    return values.size() > 1 ? std::sqrt(s / static_cast<double>(values.size() - 1)) : 0.0;
  }
};
struct Metrics {
  std::array<Stat, kOutputDim> nmse, nlpd;
};

// Fits on (xtr, ytr) and scores on (xte, yte); adds one value per output.
void Score(const Eigen::MatrixXd& xtr, const Eigen::MatrixXd& ytr, const Eigen::MatrixXd& xte,
           const Eigen::MatrixXd& yte, const rockex::gp::FitOptions& options, Metrics& m) {
  using namespace rockex::gp;
  const RockMotionFitResult fit = FitRockMotionModel(xtr, ytr, options);
  if (!fit.ok) throw std::runtime_error("training failed: " + fit.error);
  BatchPrediction p;
  const PredictStatus s = fit.model->PredictBatch(xte, false, p);
  if (!s.ok) throw std::runtime_error("prediction failed: " + s.error);
  for (int j = 0; j < kOutputDim; ++j) {
    m.nmse[static_cast<std::size_t>(j)].values.push_back(
        NormalisedMeanSquaredError(yte.col(j), p.mean.col(j), ytr.col(j).mean()));
    m.nlpd[static_cast<std::size_t>(j)].values.push_back(
        NegativeLogPredictiveDensity(yte.col(j), p.mean.col(j), p.variance.col(j)));
  }
}

void DrawPlots(const fs::path& out) { rockex::cli::RunPlotScript("eval", "eval_plots.py", {out.string()}); }

int RunEval(EvalArgs a) {
  using namespace rockex;
  const rig::Dataset data = rig::ReadDataset(a.data, 2);
  const Eigen::Index n = data.size();
  if (a.test_size < 1 || a.test_size >= n) {
    throw std::runtime_error("--test-size " + std::to_string(a.test_size) + " must be in [1, " +
                             std::to_string(n - 1) + "] for a dataset of " + std::to_string(n) + " rows");
  }
  std::vector<int> sizes;
  for (int s : a.sizes) {
    if (s >= 2 && s + a.test_size <= n) {
      sizes.push_back(s);
    } else {
      std::cerr << "eval: skipping training size " << s << ": needs " << s + a.test_size << " rows, dataset has " << n
                << "\n";
    }
  }
  if (sizes.empty()) throw std::runtime_error("no training size fits the dataset (" + std::to_string(n) + " rows)");
  const int table_size = a.table_size > 0 ? a.table_size : sizes.back();
  if (table_size + a.test_size > n) {
    throw std::runtime_error("--table-size " + std::to_string(table_size) + " needs " +
                             std::to_string(table_size + a.test_size) + " rows, dataset has " + std::to_string(n));
  }
  if (std::find(sizes.begin(), sizes.end(), table_size) == sizes.end()) sizes.push_back(table_size);
  std::sort(sizes.begin(), sizes.end());

  gp::FitOptions options;
  options.restarts = a.restarts;
  options.max_evaluations = a.max_evaluations;
  fs::create_directories(a.out);

  std::vector<Metrics> curve(sizes.size());
  Metrics mean_length;  // at table_size, lambda_r replaced by its training mean
  Metrics true_length;
  std::mt19937_64 rng(a.seed);
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(n));
  const auto t0 = std::chrono::steady_clock::now();
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    const int s = sizes[k];
    for (int r = 0; r < a.repeats; ++r) {
      std::iota(idx.begin(), idx.end(), 0);
      std::shuffle(idx.begin(), idx.end(), rng);
      const std::vector<Eigen::Index> test(idx.begin(), idx.begin() + a.test_size);
      const std::vector<Eigen::Index> train(idx.begin() + a.test_size, idx.begin() + a.test_size + s);
      Eigen::MatrixXd xtr = data.inputs(train, Eigen::all), ytr = data.outputs(train, Eigen::all);
      Eigen::MatrixXd xte = data.inputs(test, Eigen::all), yte = data.outputs(test, Eigen::all);
      options.seed = a.seed + static_cast<std::uint64_t>(1000 * k + static_cast<std::size_t>(r));
      Score(xtr, ytr, xte, yte, options, curve[k]);
      if (s == table_size) {
        for (int j = 0; j < kOutputDim; ++j) {
          true_length.nmse[static_cast<std::size_t>(j)].values.push_back(curve[k].nmse[static_cast<std::size_t>(j)].values.back());
          true_length.nlpd[static_cast<std::size_t>(j)].values.push_back(curve[k].nlpd[static_cast<std::size_t>(j)].values.back());
        }
        const double lambda_mean = xtr.col(rig::kLambdaR).mean();
        xtr.col(rig::kLambdaR).setConstant(lambda_mean);
        xte.col(rig::kLambdaR).setConstant(lambda_mean);
        Score(xtr, ytr, xte, yte, options, mean_length);
      }
      const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr, "eval: size %d repeat %d/%d: NMSE %.3g %.3g %.3g  NLPD %.3g %.3g %.3g  (%.0f s)\n", s, r + 1,
                   a.repeats, curve[k].nmse[0].values.back(), curve[k].nmse[1].values.back(),
                   curve[k].nmse[2].values.back(), curve[k].nlpd[0].values.back(), curve[k].nlpd[1].values.back(),
                   curve[k].nlpd[2].values.back(), el);
    }
  }

  {
    std::ofstream f(a.out + "/learning_curve.csv");
    f << "train_size,output,nmse_mean,nmse_std,nlpd_mean,nlpd_std,repeats,test_size\n";
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      for (int j = 0; j < kOutputDim; ++j) {
        const auto& m = curve[k];
        char line[256];
        std::snprintf(line, sizeof line, "%d,%s,%.9g,%.9g,%.9g,%.9g,%d,%d\n", sizes[k],
                      std::string(gp::kOutputNames[static_cast<std::size_t>(j)]).c_str(),
                      m.nmse[static_cast<std::size_t>(j)].mean(), m.nmse[static_cast<std::size_t>(j)].std_dev(),
                      m.nlpd[static_cast<std::size_t>(j)].mean(), m.nlpd[static_cast<std::size_t>(j)].std_dev(),
                      a.repeats, a.test_size);
        f << line;
      }
    }
    if (!f) throw std::runtime_error("cannot write " + a.out + "/learning_curve.csv");
  }
  {
    std::ofstream f(a.out + "/rock_length_effect.csv");
    f << "rock_length,output,nlpd_mean,nlpd_std,nmse_mean,nmse_std,train_size,repeats\n";
    for (int c = 0; c < 2; ++c) {
      const Metrics& m = c == 0 ? true_length : mean_length;
      for (int j = 0; j < kOutputDim; ++j) {
        char line[256];
        std::snprintf(line, sizeof line, "%s,%s,%.9g,%.9g,%.9g,%.9g,%d,%d\n", c == 0 ? "true" : "mean",
                      std::string(gp::kOutputNames[static_cast<std::size_t>(j)]).c_str(),
                      m.nlpd[static_cast<std::size_t>(j)].mean(), m.nlpd[static_cast<std::size_t>(j)].std_dev(),
                      m.nmse[static_cast<std::size_t>(j)].mean(), m.nmse[static_cast<std::size_t>(j)].std_dev(),
                      table_size, a.repeats);
        f << line;
      }
    }
    if (!f) throw std::runtime_error("cannot write " + a.out + "/rock_length_effect.csv");
  }
  std::printf("Table I (training size %d, %d repeats):\n%-6s %9s %9s %9s %9s %9s %9s\n", table_size, a.repeats, "",
              "NLPD dx", "NLPD dz", "NLPD dth", "NMSE dx", "NMSE dz", "NMSE dth");
  for (int c = 0; c < 2; ++c) {
    const Metrics& m = c == 0 ? true_length : mean_length;
    std::printf("%-6s %9.3g %9.3g %9.3g %9.3g %9.3g %9.3g\n", c == 0 ? "true" : "mean", m.nlpd[0].mean(),
                m.nlpd[1].mean(), m.nlpd[2].mean(), m.nmse[0].mean(), m.nmse[1].mean(), m.nmse[2].mean());
  }
  std::printf("wrote %s/learning_curve.csv and %s/rock_length_effect.csv\n", a.out.c_str(), a.out.c_str());
  std::fflush(stdout);
  DrawPlots(a.out);
  return 0;
}

const rockex::cli::Registrar kEval{
    "eval", "NMSE/NLPD learning curve (paper Fig. 5) and rock-length effect (Table I)",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<EvalArgs>();
      for (int s = 50; s <= 1000; s += 50) args->sizes.push_back(s);
      sub.add_option("--data", args->data, "dataset CSV")->required();
      sub.add_option("--out", args->out, "output directory")->required();
      sub.add_option("--sizes", args->sizes, "training-set sizes, comma separated")
          ->delimiter(',')
          ->check(CLI::Range(2, 1000000))
          ->capture_default_str();
      sub.add_option("--repeats", args->repeats, "random splits per size")->check(CLI::Range(1, 10000))->capture_default_str();
      sub.add_option("--test-size", args->test_size, "test points per split")->check(CLI::Range(1, 1000000))->capture_default_str();
      sub.add_option("--seed", args->seed, "seed of the splits and restarts")->capture_default_str();
      sub.add_option("--restarts", args->restarts, "optimiser restarts per fit")->check(CLI::Range(1, 1000))->capture_default_str();
      sub.add_option("--max-evaluations", args->max_evaluations, "NLL evaluations per restart")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      sub.add_option("--table-size", args->table_size, "training size for the rock-length table (default: the largest)")
          ->check(CLI::Range(0, 1000000));
      return [args] { return RunEval(*args); };
    }};

}  // namespace
