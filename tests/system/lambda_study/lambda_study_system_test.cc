// System test of `rockex lambda-study` at a small size (2 trials per rock,
// 4 steps): it collects on the simulated rig (every service a real
// process), runs the estimator over the recordings and writes
// lambda_trials.csv, lambda_steps.csv, nis_steps.csv, summary.json and lambda_study.png
// with sane contents (finite, sd >= 0, every step of every rock, the prior
// at step 0); a rerun over the same recordings reproduces the statistics,
// and so does a run pooling them from two directories; --tune-noise-scale
// finds the process-noise scale at which the NIS averages to 3.
// The model is synthetic (fixed hyperparameters): this checks the
// machinery, not the accuracy of Fig. 6.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

#include "gp/model_file.h"
#include "gp/rock_motion_model.h"
#include "process.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

// A rock pushed ahead of the bucket by a lambda-dependent fraction of its move.
std::string WriteModel(const fs::path& dir) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo[8] = {0.0, -0.05, -1.0, -0.2, 0.10, -1.57, 0.0, -0.05};
  const double hi[8] = {0.3, 0.08, 1.0, 0.3, 0.18, 1.57, 0.02, 0.05};
  const int n = 60;
  Eigen::MatrixXd x(n, 8), y(n, 3);
  for (int i = 0; i < n; ++i) {
    for (int d = 0; d < 8; ++d) x(i, d) = lo[d] + (hi[d] - lo[d]) * u(rng);
    x(i, 4) = i % 2 == 0 ? 0.10 : 0.18;
    const double push = 1.0 - 3.0 * x(i, 4);  // 0.7 for the small rock, 0.46 for the large
    y(i, 0) = -push * x(i, 6) * std::cos(x(i, 5));
    y(i, 1) = -push * x(i, 6) * std::sin(x(i, 5));
    y(i, 2) = 0.0;
  }
  gp::OutputHyperparameters h;
  for (int j = 0; j < 3; ++j) {
    h[j].length_scales.resize(8);
    h[j].length_scales << 0.3, 0.3, 2.0, 2.0, 0.1, 2.0, 0.02, 0.2;
    h[j].signal_variance = j < 2 ? 1e-4 : 1e-2;
    h[j].noise_variance = j < 2 ? 1e-6 : 1e-3;
  }
  std::string error;
  auto m = gp::RockMotionModel::Create(x, y, h, &error);
  if (!m) throw std::runtime_error("model: " + error);
  const std::string path = (dir / "synthetic.pb").string();
  gp::SaveModelFile(path, *m, gp::ModelProvenance{});
  return path;
}

std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::vector<std::map<std::string, std::string>> rows;
  if (!std::getline(f, line)) return rows;
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) head.push_back(c);
  while (std::getline(f, line)) {
    std::map<std::string, std::string> row;
    std::stringstream ls(line);
    std::string c;
    for (std::size_t i = 0; i < head.size(); ++i) {
      c.clear();
      std::getline(ls, c, ',');
      row[head[i]] = c;
    }
    rows.push_back(row);
  }
  return rows;
}

std::string Slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

std::pair<int, std::string> RunTool(std::vector<std::string> argv) {
  test::Process p(std::move(argv));
  std::string all;
  for (const auto& l : p.ReadAll(170s)) all += l + "\n";
  const auto rc = p.Wait(30s);
  return {rc ? *rc : -1, all};
}

TEST(LambdaStudySystem, SmallStudyWritesSaneStatisticsAndAPlot) {
  const fs::path dir = fs::temp_directory_path() / ("lambda_study_system_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string model = WriteModel(dir);
  const std::string rockex = test::BinPath("rockex");
  const std::string domain = std::to_string(test::TestDomain());
  const std::string rig = "ls" + std::to_string(::getpid());
  const fs::path out = dir / "study";
  const auto [rc, log] = RunTool({rockex, "--domain", domain, "--rig", rig, "--log-level", "warn", "lambda-study", "--model",
                              model, "--trials", "2", "--steps", "4", "--seed", "11", "--out", out.string()});
  ASSERT_EQ(rc, 0) << log;
  int trial_lines = 0;
  for (std::size_t at = log.find("\ntrial "); at != std::string::npos; at = log.find("\ntrial ", at + 1)) ++trial_lines;
  EXPECT_EQ(trial_lines, 4) << log;
  EXPECT_NE(log.find("time-averaged NIS"), std::string::npos) << log;

  const auto steps = ReadCsv(out / "lambda_steps.csv");
  std::map<std::string, int> per_rock;
  for (const auto& r : steps) {
    ++per_rock[r.at("rock_id")];
    const double mean = std::stod(r.at("mean_m")), sd = std::stod(r.at("sd_m"));
    const double fsd = std::stod(r.at("mean_filter_sd_m"));
    EXPECT_TRUE(std::isfinite(mean) && std::isfinite(sd) && std::isfinite(fsd)) << r.at("step");
    EXPECT_GE(sd, 0.0);
    EXPECT_GT(fsd, 0.0);
    EXPECT_GE(mean, 0.10 - 1e-9);  // kept to the model's training range of lambda_r (its two rocks)
    EXPECT_LE(mean, 0.18 + 1e-9);
    EXPECT_EQ(r.at("trials"), "2");
    if (r.at("step") == "0") {
      EXPECT_NEAR(mean, 0.15, 1e-9);  // the configured prior
      EXPECT_NEAR(sd, 0.0, 1e-12);
      EXPECT_NEAR(fsd, 0.05, 1e-9);
    }
  }
  EXPECT_EQ(per_rock["train_small"], 5);  // steps 0..4
  EXPECT_EQ(per_rock["train_large"], 5);
  const auto trials = ReadCsv(out / "lambda_trials.csv");
  EXPECT_EQ(trials.size(), 20u);
  std::map<std::string, std::vector<double>> nis_of_step;
  for (const auto& r : trials) {
    const double truth = std::stod(r.at("true_length_m"));
    EXPECT_NEAR(truth, r.at("rock_id") == "train_small" ? 0.10 : 0.18, 1e-9);
    if (!r.at("nis").empty()) nis_of_step[r.at("step")].push_back(std::stod(r.at("nis")));
  }
  // NIS per step: the trials' NIS of that step, summarised.
  const auto nis_steps = ReadCsv(out / "nis_steps.csv");
  ASSERT_EQ(nis_steps.size(), nis_of_step.size());
  ASSERT_FALSE(nis_steps.empty());
  for (const auto& r : nis_steps) {
    const auto& v = nis_of_step.at(r.at("step"));
    EXPECT_EQ(std::stoul(r.at("updates")), v.size()) << r.at("step");
    EXPECT_NEAR(std::stod(r.at("mean")), std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size()),
                1e-6 * (1.0 + std::stod(r.at("mean"))));
    EXPECT_NEAR(std::stod(r.at("max")), *std::max_element(v.begin(), v.end()), 1e-6 * (1.0 + std::stod(r.at("max"))));
    EXPECT_LE(std::stod(r.at("median")), std::stod(r.at("p95")));
  }
  const std::string summary = Slurp(out / "summary.json");
  EXPECT_NE(summary.find("\"nis\": {\"samples\": "), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"trial_bootstrap\": {\"trials\": 4, "), std::string::npos) << summary;
  EXPECT_EQ(summary.find("null"), std::string::npos) << summary;
  const std::string png = Slurp(out / "lambda_study.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");

  // The estimation half alone, over the same recordings: the same numbers.
  const fs::path again = dir / "again";
  const auto [rc2, log2] = RunTool({rockex, "lambda-study", "--model", model, "--recordings", (out / "recordings").string(),
                                "--no-plot", "--out", again.string()});
  ASSERT_EQ(rc2, 0) << log2;
  EXPECT_EQ(Slurp(again / "lambda_steps.csv"), Slurp(out / "lambda_steps.csv"));
  EXPECT_EQ(Slurp(again / "nis_steps.csv"), Slurp(out / "nis_steps.csv"));
  EXPECT_EQ(Slurp(again / "summary.json"), summary);  // the bootstrap is seeded

  // The same recordings split over two directories and pooled: the same study.
  const fs::path part_a = dir / "part_a", part_b = dir / "part_b";
  fs::create_directories(part_a);
  fs::create_directories(part_b);
  std::vector<fs::path> recs;
  for (const auto& e : fs::directory_iterator(out / "recordings")) {
    if (e.path().extension() == ".mcap") recs.push_back(e.path());
  }
  std::sort(recs.begin(), recs.end());
  ASSERT_GE(recs.size(), 4u);
  for (std::size_t i = 0; i < recs.size(); ++i) {
    fs::create_symlink(recs[i], (i < recs.size() / 2 ? part_a : part_b) / recs[i].filename());
  }
  const fs::path pooled = dir / "pooled";
  const auto [rc3, log3] = RunTool({rockex, "lambda-study", "--model", model, "--recordings", part_a.string(),
                                    "--recordings", part_b.string(), "--no-plot", "--out", pooled.string()});
  ASSERT_EQ(rc3, 0) << log3;
  EXPECT_EQ(Slurp(pooled / "lambda_steps.csv"), Slurp(out / "lambda_steps.csv"));
  EXPECT_EQ(Slurp(pooled / "nis_steps.csv"), Slurp(out / "nis_steps.csv"));
  // --tune-noise-scale from a scale 8x too large: the study is reported at
  // the scale that makes the time-averaged NIS 3 (to 0.2 %), and at that
  // scale given explicitly the same NIS comes out.
  const fs::path tuned = dir / "tuned";
  const auto [rc5, log5] = RunTool({rockex, "lambda-study", "--model", model, "--recordings", (out / "recordings").string(),
                                    "--process-noise-scale", "8", "--tune-noise-scale", "--no-plot", "--out",
                                    tuned.string()});
  ASSERT_EQ(rc5, 0) << log5;
  const std::string tuned_summary = Slurp(tuned / "summary.json");
  EXPECT_NE(tuned_summary.find("\"process_noise_scale_tuned\": true"), std::string::npos) << tuned_summary;
  auto number_after = [](const std::string& text, const std::string& key) {
    const auto at = text.find("\"" + key + "\": ");
    return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size() + 4));
  };
  const double scale = number_after(tuned_summary, "process_noise_scale");
  const double tuned_nis = number_after(tuned_summary, "average");
  EXPECT_NEAR(tuned_nis, 3.0, 0.0061) << log5;
  EXPECT_GT(scale, 0.0);
  EXPECT_LT(scale, 4.0) << log5;  // moved from 8 (at scale 1 this model's NIS averages about 3)
  const fs::path given = dir / "given";
  char scale_text[32];
  std::snprintf(scale_text, sizeof scale_text, "%.9g", scale);
  const auto [rc6, log6] = RunTool({rockex, "lambda-study", "--model", model, "--recordings", (out / "recordings").string(),
                                    "--process-noise-scale", scale_text, "--no-plot", "--out", given.string()});
  ASSERT_EQ(rc6, 0) << log6;
  EXPECT_NEAR(number_after(Slurp(given / "summary.json"), "average"), tuned_nis, 1e-4);
  EXPECT_NEAR(number_after(summary, "process_noise_scale"), 1.0, 0.0);  // untuned: eq. 17

  const fs::path twice_err = dir / "twice.stderr";
  test::Process twice({rockex, "lambda-study", "--model", model, "--recordings", part_a.string(), "--recordings",
                       part_a.string(), "--no-plot", "--out", (dir / "twice").string()},
                      {}, twice_err.string());
  twice.ReadAll(60s);
  const auto rc4 = twice.Wait(30s);
  ASSERT_TRUE(rc4.has_value());
  EXPECT_NE(*rc4, 0);
  EXPECT_NE(Slurp(twice_err).find("given twice"), std::string::npos) << Slurp(twice_err);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
