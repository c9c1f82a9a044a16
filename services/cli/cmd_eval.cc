// rockex-cli-requires: rockex_gp rockex_rig rockex_proto
// `rockex eval`: the paper's model evaluation (section VI.A): NMSE (eq. 23)
// and NLPD (eq. 24) per output against training-set size over random
// train/test splits (Fig. 5), and true vs mean rock length (Table I). With
// --sparse, sparse models on the same splits beside the exact one.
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
  bool by_episode = false;  // test rows are whole episodes (at least test_size rows), not random rows
  std::vector<int> sparse;  // M of the sparse models compared with the exact one on each split
  std::string mean = "zero";  // every model's prior mean (gp::MeanFunctionName)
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

// Scores a fitted model on (xte, yte); adds one value per output.
void ScoreModel(const rockex::gp::RockMotionModel& model, const Eigen::MatrixXd& ytr, const Eigen::MatrixXd& xte,
                const Eigen::MatrixXd& yte, Metrics& m) {
  using namespace rockex::gp;
  BatchPrediction p;
  const PredictStatus s = model.PredictBatch(xte, false, p);
  if (!s.ok) throw std::runtime_error("prediction failed: " + s.error);
  for (int j = 0; j < kOutputDim; ++j) {
    m.nmse[static_cast<std::size_t>(j)].values.push_back(
        NormalisedMeanSquaredError(yte.col(j), p.mean.col(j), ytr.col(j).mean()));
    m.nlpd[static_cast<std::size_t>(j)].values.push_back(
        NegativeLogPredictiveDensity(yte.col(j), p.mean.col(j), p.variance.col(j)));
  }
}

// Fits on (xtr, ytr) and scores on (xte, yte); adds one value per output.
void Score(const Eigen::MatrixXd& xtr, const Eigen::MatrixXd& ytr, const Eigen::MatrixXd& xte,
           const Eigen::MatrixXd& yte, const rockex::gp::FitOptions& options, rockex::gp::MeanFunction mean,
           Metrics& m) {
  const rockex::gp::RockMotionFitResult fit = rockex::gp::FitRockMotionModel(xtr, ytr, options, {}, mean);
  if (!fit.ok) throw std::runtime_error("training failed: " + fit.error);
  ScoreModel(*fit.model, ytr, xte, yte, m);
}

// The same with a sparse model of M inducing inputs per output.
void ScoreSparse(const Eigen::MatrixXd& xtr, const Eigen::MatrixXd& ytr, const Eigen::MatrixXd& xte,
                 const Eigen::MatrixXd& yte, const rockex::gp::FitOptions& options, int m_inducing,
                 rockex::gp::MeanFunction mean, Metrics& m) {
  rockex::gp::SparseFitOptions o;
  o.fit = options;
  o.inducing_size = std::min<Eigen::Index>(m_inducing, xtr.rows());
  const rockex::gp::SparseRockMotionFitResult fit = rockex::gp::FitSparseRockMotionModel(xtr, ytr, o, {}, mean);
  if (!fit.ok) throw std::runtime_error("sparse training failed: " + fit.error);
  ScoreModel(*fit.model, ytr, xte, yte, m);
}

void DrawPlots(const fs::path& out) { rockex::cli::RunPlotScript("eval", "eval_plots.py", {out.string()}); }

int RunEval(EvalArgs a) {
  using namespace rockex;
  const rig::Dataset data = rig::ReadDataset(a.data, 2);
  const gp::MeanFunction mean = *gp::ParseMeanFunction(a.mean);  // checked by the option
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
  if (a.by_episode && !data.has_episodes()) {
    throw std::runtime_error("--by-episode needs a dataset with episode,rock_id columns");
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
  // sparse_curve[k][i]: size k, M = a.sparse[i], on the same splits as curve[k].
  std::vector<std::vector<Metrics>> sparse_curve(sizes.size(), std::vector<Metrics>(a.sparse.size()));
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
      std::size_t test_rows = static_cast<std::size_t>(a.test_size);
      if (a.by_episode) {
        // Episodes in a random order; test rows are the first episodes' rows up to at least test_size.
        std::vector<std::int64_t> episodes(data.episode);
        std::sort(episodes.begin(), episodes.end());
        episodes.erase(std::unique(episodes.begin(), episodes.end()), episodes.end());
        std::shuffle(episodes.begin(), episodes.end(), rng);
        std::vector<char> in_test(static_cast<std::size_t>(n), 0);
        test_rows = 0;
        for (std::size_t e = 0; e < episodes.size() && test_rows < static_cast<std::size_t>(a.test_size); ++e) {
          for (Eigen::Index i = 0; i < n; ++i) {
            if (data.episode[static_cast<std::size_t>(i)] == episodes[e]) {
              in_test[static_cast<std::size_t>(i)] = 1;
              ++test_rows;
            }
          }
        }
        std::stable_partition(idx.begin(), idx.end(), [&](Eigen::Index i) { return in_test[static_cast<std::size_t>(i)] != 0; });
        if (test_rows + static_cast<std::size_t>(s) > static_cast<std::size_t>(n)) {
          throw std::runtime_error("eval: an episode split left " + std::to_string(n - static_cast<Eigen::Index>(test_rows)) +
                                   " training rows, fewer than the training size " + std::to_string(s));
        }
      }
      const auto test_end = idx.begin() + static_cast<std::ptrdiff_t>(test_rows);
      const std::vector<Eigen::Index> test(idx.begin(), test_end);
      const std::vector<Eigen::Index> train(test_end, test_end + s);
      Eigen::MatrixXd xtr = data.inputs(train, Eigen::all), ytr = data.outputs(train, Eigen::all);
      Eigen::MatrixXd xte = data.inputs(test, Eigen::all), yte = data.outputs(test, Eigen::all);
      options.seed = a.seed + static_cast<std::uint64_t>(1000 * k + static_cast<std::size_t>(r));
      Score(xtr, ytr, xte, yte, options, mean, curve[k]);
      for (std::size_t i = 0; i < a.sparse.size(); ++i) {
        ScoreSparse(xtr, ytr, xte, yte, options, a.sparse[i], mean, sparse_curve[k][i]);
        std::fprintf(stderr, "eval: size %d repeat %d/%d sparse M=%d: NMSE %.3g %.3g %.3g  NLPD %.3g %.3g %.3g\n", s,
                     r + 1, a.repeats, a.sparse[i], sparse_curve[k][i].nmse[0].values.back(),
                     sparse_curve[k][i].nmse[1].values.back(), sparse_curve[k][i].nmse[2].values.back(),
                     sparse_curve[k][i].nlpd[0].values.back(), sparse_curve[k][i].nlpd[1].values.back(),
                     sparse_curve[k][i].nlpd[2].values.back());
      }
      if (s == table_size) {
        for (int j = 0; j < kOutputDim; ++j) {
          true_length.nmse[static_cast<std::size_t>(j)].values.push_back(curve[k].nmse[static_cast<std::size_t>(j)].values.back());
          true_length.nlpd[static_cast<std::size_t>(j)].values.push_back(curve[k].nlpd[static_cast<std::size_t>(j)].values.back());
        }
        const double lambda_mean = xtr.col(rig::kLambdaR).mean();
        xtr.col(rig::kLambdaR).setConstant(lambda_mean);
        xte.col(rig::kLambdaR).setConstant(lambda_mean);
        Score(xtr, ytr, xte, yte, options, mean, mean_length);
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
  if (!a.sparse.empty()) {
    // Paired over the splits: NLPD difference (sparse - exact, nats per point) and NMSE ratio (sparse / exact).
    std::ofstream f(a.out + "/sparse_vs_exact.csv");
    f << "train_size,output,inducing_size,nmse_exact,nmse_sparse,nmse_ratio_mean,nlpd_exact,nlpd_sparse,"
         "nlpd_diff_mean,nlpd_diff_std,repeats,test_size\n";
    std::printf("sparse vs exact, same splits (%d repeats, %d test points): NMSE ratio sparse/exact, NLPD sparse - exact\n"
                "%6s %6s %-8s %10s %10s %10s %10s\n",
                a.repeats, a.test_size, "N", "M", "output", "NMSE exact", "NMSE ratio", "NLPD exact", "NLPD diff");
    for (std::size_t k = 0; k < sizes.size(); ++k) {
      for (std::size_t i = 0; i < a.sparse.size(); ++i) {
        for (int j = 0; j < kOutputDim; ++j) {
          const auto jj = static_cast<std::size_t>(j);
          const Metrics& e = curve[k];
          const Metrics& sp = sparse_curve[k][i];
          Stat ratio, diff;
          for (std::size_t r = 0; r < e.nmse[jj].values.size(); ++r) {
            ratio.values.push_back(sp.nmse[jj].values[r] / e.nmse[jj].values[r]);
            diff.values.push_back(sp.nlpd[jj].values[r] - e.nlpd[jj].values[r]);
          }
          char line[320];
          std::snprintf(line, sizeof line, "%d,%s,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d\n", sizes[k],
                        std::string(gp::kOutputNames[jj]).c_str(), a.sparse[i], e.nmse[jj].mean(), sp.nmse[jj].mean(),
                        ratio.mean(), e.nlpd[jj].mean(), sp.nlpd[jj].mean(), diff.mean(), diff.std_dev(), a.repeats,
                        a.test_size);
          f << line;
          std::printf("%6d %6d %-8s %10.4g %10.4g %10.4g %+10.4g\n", sizes[k], a.sparse[i],
                      std::string(gp::kOutputNames[jj]).c_str(), e.nmse[jj].mean(), ratio.mean(), e.nlpd[jj].mean(),
                      diff.mean());
        }
      }
    }
    if (!f) throw std::runtime_error("cannot write " + a.out + "/sparse_vs_exact.csv");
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
      sub.add_flag("--by-episode", args->by_episode,
                   "test on whole episodes (at least --test-size rows), train on rows of the other episodes");
      sub.add_option("--mean", args->mean, "every model's prior mean: zero (the paper) or bucket_kinematic")
          ->check(CLI::IsMember({"zero", "bucket_kinematic"}))
          ->capture_default_str();
      sub.add_option("--sparse", args->sparse,
                     "also fit sparse models with these M (comma separated; capped at the training size) on the same "
                     "splits and write sparse_vs_exact.csv")
          ->delimiter(',')
          ->check(CLI::Range(1, 100000));
      sub.add_option("--table-size", args->table_size, "training size for the rock-length table (default: the largest)")
          ->check(CLI::Range(0, 1000000));
      return [args] { return RunEval(*args); };
    }};

}  // namespace
