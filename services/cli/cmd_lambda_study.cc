// rockex-cli-requires: rockex_cli_core rockex_estimator_offline rockex_estimator_options rockex_gp
// `rockex lambda-study`: the paper's Fig. 6 (Sec. VI.B) on the simulator.
// For each rock (default: the two training rocks), --trials episodes of
// random forward motion as in the data collection (`rockex collect
// --spawn-rig --sim-small`, run as a child: the full rig stack, the arm
// driver's trajectories and the mocap bridge's noise, recorded to MCAP);
// then the estimator service's own code path (EstimatorCore through
// EstimateRecording, as `rockex estimate`) over every recording with a
// local model; the lambda_r estimate per step is summarised across trials.
// --recordings DIR skips the collection and uses existing recordings; repeat
// it to pool several collections (seeds) into one study, which a heavy NIS
// tail needs: one 60-trial seed's average moves by more than the chi-square
// bounds are wide.
// Why recordings rather than sim::World in-process: the trials then see what
// the training data saw (the arm driver's servo trajectories, the mocap
// bridge's noise and timing, step-end pose matching) and the estimator runs
// exactly as the service and `rockex estimate` run it; the recordings stay
// behind for re-running the filter with other settings in seconds.
//
// Writes to --out: lambda_trials.csv (every trial, every step),
// lambda_steps.csv (per rock and step: trials, mean, sd across trials, mean
// filter sd), nis_steps.csv (per step: updates, mean, median, 95th
// percentile and largest NIS), summary.json (figures at steps 0, 10, 20 and
// the last; the time-averaged NIS against its 95 % chi-square bounds, its
// shape, and a trial bootstrap interval of the same average) and
// lambda_study.png (services/cli/plots/lambda_study.py).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>

#include "cli/command.h"
#include "cli/lambda_study.h"
#include "cli/plot_script.h"
#include "cli/run_self.h"
#include "estimator/estimator_core.h"
#include "estimator/filter_options.h"
#include "estimator/offline.h"
#include "gp/model_file.h"
#include "ukf/consistency.h"
#include "ukf/noise_scale_tuning.h"
#include "util/percentile.h"

namespace {
using namespace rockex;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

struct StudyOptions {
  std::string model, out;
  std::vector<std::string> recordings;
  int trials = 30;
  int steps = 25;
  uint64_t seed = 6;
  std::vector<std::string> rocks{"train_small", "train_large"};
  std::string soil = "flat";
  std::string noise_mode = "weighted-mean";
  std::string target_noise = "keep";
  bool no_plot = false;
  bool tune_noise_scale = false;
  std::vector<std::string> collect_args;
  estimator::EstimatorConfig config;
};

// Runs `rockex collect` as a child (cli::RunSelf), echoing its lines.
void Collect(const StudyOptions& o, const util::CommonOptions& common, const fs::path& rec_dir) {
  util::CommonOptions child = common;
  child.log_level = "warn";
  std::string rocks;
  for (const auto& r : o.rocks) rocks += (rocks.empty() ? "" : ",") + r;
  std::vector<std::string> args{"collect", "--spawn-rig", "--sim-small", "--episodes",
                                std::to_string(o.trials * static_cast<int>(o.rocks.size())), "--steps",
                                std::to_string(o.steps), "--rocks", rocks, "--soil", o.soil, "--seed",
                                std::to_string(o.seed), "--out", rec_dir.string()};
  args.insert(args.end(), o.collect_args.begin(), o.collect_args.end());
  const fs::path log = rec_dir / "collect.stderr.log";
  const int rc = cli::RunSelf(args, &child, "collect: ", log);
  if (rc != 0) {
    throw std::runtime_error("rockex collect failed (exit " + (rc >= 0 ? std::to_string(rc) : std::string("?")) +
                             "); see " + log.string());
  }
}

struct RockSummary {
  std::string rock_id;
  double true_length_m = 0.0;
  std::vector<cli::LambdaTrial> trials;
  std::vector<cli::LambdaStepStats> stats;
};

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string CsvNum(double v) {
  if (!std::isfinite(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// One episode's estimates as a Fig. 6 trial.
struct StudyTrial {
  uint32_t episode = 0;
  std::string rock_id;
  double rock_length_m = 0.0;
  bool undecodable = false;  // its recording had undecodable samples (skipped)
  cli::LambdaTrial t;
};

// The estimator service's core over every recording (EstimateRecording, as
// `rockex estimate`), one trial per initialised episode with a true length.
std::vector<StudyTrial> RunTrials(const std::vector<fs::path>& files, gp::BatchPredictor& model,
                                  const estimator::EstimatorConfig& config) {
  std::vector<StudyTrial> out;
  for (const fs::path& file : files) {
    estimator::EstimatorCore core(model, config);
    std::vector<rig::RockEstimate> estimates;
    const estimator::OfflineStats stats = estimator::EstimateRecording(
        file.string(), core, [&](const rig::RockEstimate& e) { estimates.push_back(e); });
    for (const estimator::RecordedEpisode& ep : stats.episodes) {
      std::vector<rig::RockEstimate> mine;
      for (const auto& e : estimates) {
        if (e.episode == ep.episode) mine.push_back(e);
      }
      cli::LambdaTrial t = cli::TrialFromEstimates(mine, ep.rock_id, ep.rock_length_m);
      if (t.length_m.size() < 2 || ep.rock_length_m <= 0.0) continue;  // never initialised or no truth
      out.push_back({ep.episode, ep.rock_id, ep.rock_length_m, stats.undecodable > 0, std::move(t)});
    }
  }
  return out;
}

// Every finite NIS of the trials (a step without an update has NaN), in order.
std::vector<double> FiniteNis(const std::vector<StudyTrial>& trials) {
  std::vector<double> out;
  for (const auto& tr : trials) {
    for (double v : tr.t.nis) {
      if (std::isfinite(v)) out.push_back(v);
    }
  }
  return out;
}

struct TunedScale {
  double scale = 1.0;
  std::vector<StudyTrial> trials;  // the filter's run at that scale
};

// The process-noise scale at which these recordings' time-averaged NIS is
// dim(z) (ukf::TuneNoiseScale: from the configured scale, within [1/64,
// 64], to 0.2 %), with the trials of the run at it, so the study is not run
// once more.
TunedScale TuneNoiseScale(const std::vector<fs::path>& files, gp::BatchPredictor& model,
                          estimator::EstimatorConfig config) {
  std::vector<std::vector<StudyTrial>> runs;
  auto average_nis = [&](double scale) {
    config.ukf.transition.variance_scale = scale;
    std::vector<StudyTrial> trials = RunTrials(files, model, config);
    const std::vector<double> nis = FiniteNis(trials);
    if (nis.empty()) throw std::runtime_error("tune: no NIS in the recordings");
    const double a = ukf::AverageNisTest(nis, ukf::kMeasurementDim).average_nis;
    std::printf("tune %zu: process-noise scale %.4f -> time-averaged NIS %.4f (target %d)\n", runs.size() + 1, scale,
                a, ukf::kMeasurementDim);
    std::fflush(stdout);
    if (!(a > 0.0)) throw std::runtime_error("tune: every NIS in the recordings is 0");
    runs.push_back(std::move(trials));
    return a;
  };
  ukf::NoiseScaleSearch search;
  search.start_scale = config.ukf.transition.variance_scale;
  search.target_average_nis = ukf::kMeasurementDim;
  const ukf::NoiseScaleResult r = ukf::TuneNoiseScale(average_nis, search);
  if (!r.bracketed) {
    throw std::runtime_error(std::string("tune: the NIS averages ") + (r.above ? "above" : "below") +
                             " 3 at every process-noise scale in [1/64, 64]");
  }
  return {r.scale, std::move(runs[static_cast<std::size_t>(r.best_evaluation)])};
}

// Step 1: the recordings, collected here unless --recordings names them.
std::vector<fs::path> RecordingDirs(const StudyOptions& o, const util::CommonOptions& common, const fs::path& out) {
  std::vector<fs::path> rec_dirs;
  for (const std::string& d : o.recordings) {
    const fs::path c = fs::canonical(d);
    if (std::find(rec_dirs.begin(), rec_dirs.end(), c) != rec_dirs.end()) {
      throw CLI::ValidationError("--recordings", d + " is given twice (its trials would count twice)");
    }
    rec_dirs.push_back(c);
  }
  if (rec_dirs.empty()) {
    const fs::path rec_dir = out / "recordings";
    fs::create_directories(rec_dir);
    Collect(o, common, rec_dir);
    rec_dirs.push_back(rec_dir);
  }
  return rec_dirs;
}

// Every .mcap, sorted within each directory, directories in the order given.
std::vector<fs::path> RecordingFiles(const std::vector<fs::path>& rec_dirs) {
  std::vector<fs::path> files;
  for (const fs::path& rec_dir : rec_dirs) {
    std::vector<fs::path> here;
    for (const auto& entry : fs::directory_iterator(rec_dir)) {
      if (entry.path().extension() == ".mcap") here.push_back(entry.path());
    }
    std::sort(here.begin(), here.end());
    files.insert(files.end(), here.begin(), here.end());
  }
  return files;
}

// Step 2: the filter as the estimator service runs it, on the model file's
// domain. The GP knows lambda_r only over its training range (outside it
// the prediction reverts to the prior mean, which "explains" a still rock):
// the filter runs on that range, narrowed by explicit flags.
struct StudyFilter {
  estimator::EstimatorConfig config;
  estimator::ModelDomain domain;
  double prior_m = 0.0;
};

StudyFilter FilterFor(const StudyOptions& o, const gp::LoadedModel& loaded) {
  StudyFilter f;
  f.config = o.config;
  f.config.ukf.transition.noise_mode =
      o.noise_mode == "mean-point" ? ukf::ProcessNoiseMode::kAtMeanPoint : ukf::ProcessNoiseMode::kWeightedMean;
  f.config.ukf.subtract_target_noise = o.target_noise == "subtract";
  estimator::SetModelFileDomain(f.config, loaded);
  std::string domain_error;
  const auto domain = estimator::Narrowed(*f.config.model_domain, f.config.limits, domain_error);
  if (!domain) throw CLI::ValidationError("--min-length-m/--max-length-m", domain_error);
  f.domain = *domain;
  f.prior_m = std::clamp(f.config.initial_length_m, domain->min_length_m, domain->max_length_m);
  std::printf("lambda-study: model %s (lambda_r trained on [%.3f, %.3f] m), filter range [%.3f, %.3f] m, "
              "longest trained dL_b %.4f m, prior %.3f m (sd %.3f m), process noise %s x %.4g, target "
              "noise %s\n",
              loaded.file_hash.c_str(), loaded.input_min(ukf::kLambdaR), loaded.input_max(ukf::kLambdaR),
              domain->min_length_m, domain->max_length_m, domain->max_dl_m, f.prior_m,
              std::sqrt(f.config.initial_length_variance), o.noise_mode.c_str(),
              f.config.ukf.transition.variance_scale, o.target_noise.c_str());
  return f;
}

// The trials regrouped for the outputs.
struct StudyTables {
  std::map<std::string, RockSummary> rocks;
  std::vector<std::vector<double>> trial_nis;           // per trial, for the bootstrap
  std::map<std::size_t, std::vector<double>> step_nis;  // per step, for nis_steps.csv
  int trials = 0;
};

// Step 4: lambda_trials.csv and one line per trial.
StudyTables WriteTrials(std::vector<StudyTrial>& study, const fs::path& out) {
  StudyTables tables;
  std::ofstream trials_csv(out / "lambda_trials.csv", std::ios::trunc);
  trials_csv << "trial,episode,rock_id,true_length_m,step,lambda_r,var_lambda_r,nis\n";
  int& trial = tables.trials;
  for (StudyTrial& tr : study) {
    cli::LambdaTrial& t = tr.t;
    ++trial;
    std::vector<double>& this_trial = tables.trial_nis.emplace_back();
    for (std::size_t k = 0; k < t.length_m.size(); ++k) {
      trials_csv << trial << ',' << tr.episode << ',' << tr.rock_id << ',' << CsvNum(tr.rock_length_m) << ',' << k
                 << ',' << CsvNum(t.length_m[k]) << ',' << CsvNum(t.length_variance[k]) << ',' << CsvNum(t.nis[k])
                 << '\n';
      if (std::isfinite(t.nis[k])) {
        this_trial.push_back(t.nis[k]);
        tables.step_nis[k].push_back(t.nis[k]);
      }
    }
    const double trial_mean =
        this_trial.empty() ? 0.0 : std::accumulate(this_trial.begin(), this_trial.end(), 0.0) / this_trial.size();
    const std::size_t last = t.length_m.size() - 1;
    std::printf("trial %d: episode %u rock %s (%.3f m): %zu steps, lambda_r %.4f m (filter sd %.4f m), "
                "mean NIS %.2f over %zu updates%s\n",
                trial, tr.episode, tr.rock_id.c_str(), tr.rock_length_m, last, t.length_m[last],
                std::sqrt(t.length_variance[last]), trial_mean, this_trial.size(),
                tr.undecodable ? " (undecodable samples skipped)" : "");
    std::fflush(stdout);
    RockSummary& r = tables.rocks[tr.rock_id];
    r.rock_id = tr.rock_id;
    r.true_length_m = tr.rock_length_m;
    r.trials.push_back(std::move(t));
  }
  return tables;
}

// Step 5: lambda_steps.csv, each rock's figures at steps 0, 10, 20 and the
// last (printed, and summary.json's "rocks" entries into `json`).
void WriteSteps(std::map<std::string, RockSummary>& rocks, const fs::path& out, std::ostream& json) {
  std::ofstream steps_csv(out / "lambda_steps.csv", std::ios::trunc);
  steps_csv << "rock_id,true_length_m,step,trials,mean_m,sd_m,mean_filter_sd_m\n";
  bool first_rock = true;
  for (auto& [id, r] : rocks) {
    r.stats = cli::LambdaStatsPerStep(r.trials);
    for (const auto& s : r.stats) {
      steps_csv << id << ',' << CsvNum(r.true_length_m) << ',' << s.step << ',' << s.trials << ',' << CsvNum(s.mean_m)
                << ',' << CsvNum(s.sd_m) << ',' << CsvNum(s.mean_filter_sd_m) << '\n';
    }
    json << (first_rock ? "\n" : ",\n") << "    {\"rock_id\": \"" << id << "\", \"true_length_m\": "
         << Num(r.true_length_m) << ", \"trials\": " << r.trials.size() << ", \"at_step\": [";
    first_rock = false;
    const int last = static_cast<int>(r.stats.size()) - 1;
    std::vector<int> at;
    for (int k : {0, 10, 20, last}) {
      if (k <= last && std::find(at.begin(), at.end(), k) == at.end()) at.push_back(k);
    }
    bool first = true;
    std::printf("%s (true %.3f m):", id.c_str(), r.true_length_m);
    for (int k : at) {
      const auto& s = r.stats[static_cast<std::size_t>(k)];
      const double rel = (s.mean_m - r.true_length_m) / r.true_length_m;
      json << (first ? "" : ", ") << "{\"step\": " << k << ", \"trials\": " << s.trials << ", \"mean_m\": "
           << Num(s.mean_m) << ", \"sd_m\": " << Num(s.sd_m) << ", \"mean_filter_sd_m\": " << Num(s.mean_filter_sd_m)
           << ", \"relative_error\": " << Num(rel) << "}";
      first = false;
      std::printf("  step %d: %.4f +- %.4f m (filter sd %.4f, %+.1f %%)", k, s.mean_m, s.sd_m, s.mean_filter_sd_m,
                  100.0 * rel);
    }
    std::printf("\n");
    json << "]}";
  }
}

// Step 6: the filter's consistency: nis_steps.csv, the time-averaged NIS
// against its chi-square bounds, its shape beside it (a filter conservative
// in the bulk with a heavy tail can average m and still be wrong) and the
// trial bootstrap of the same average (ukf/consistency.h); summary.json's
// "nis" entry into `json`.
void WriteConsistency(const StudyTables& tables, const std::vector<double>& all_nis, const fs::path& out,
                      std::ostream& json) {
  const ukf::NisConsistency nis = ukf::AverageNisTest(all_nis, ukf::kMeasurementDim, 0.95);
  const ukf::NisShape shape = ukf::ShapeOfNis(all_nis, ukf::kMeasurementDim);
  // The chi-square bounds assume independent chi2 draws; the trial bootstrap
  // is the spread of the same average given the data's own tail and the
  // correlation of a trial's updates. A fixed seed: the figure depends on
  // the recordings only.
  std::optional<ukf::NisBootstrap> boot;
  if (tables.trial_nis.size() >= 2) boot = ukf::BootstrapAverageNis(tables.trial_nis, ukf::kMeasurementDim, 0.95, 4000, 1);
  {
    std::ofstream f(out / "nis_steps.csv", std::ios::trunc);
    f << "step,updates,mean,median,p95,max\n";
    for (const auto& [k, v] : tables.step_nis) {
      const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
      f << k << ',' << v.size() << ',' << CsvNum(mean) << ',' << CsvNum(util::Percentile(v, 0.5)) << ','
        << CsvNum(util::Percentile(v, 0.95)) << ',' << CsvNum(*std::max_element(v.begin(), v.end())) << '\n';
    }
  }
  json << "\n  ],\n  \"nis\": {\"samples\": " << nis.samples << ", \"average\": " << Num(nis.average_nis)
       << ", \"lower_95\": " << Num(nis.lower) << ", \"upper_95\": " << Num(nis.upper)
       << ", \"within\": " << (nis.within ? "true" : "false") << ", \"median\": " << Num(shape.median)
       << ", \"chi2_median\": " << Num(shape.chi2_median) << ", \"above_chi2_95\": " << Num(shape.above_95)
       << ", \"above_chi2_9999\": " << Num(shape.above_9999)
       << ", \"top_1_percent_share\": " << Num(shape.top_percent_share);
  if (boot) {
    json << ", \"trial_bootstrap\": {\"trials\": " << boot->runs << ", \"lower_95\": " << Num(boot->lower)
         << ", \"upper_95\": " << Num(boot->upper) << ", \"sd\": " << Num(boot->sd)
         << ", \"contains_3\": " << (boot->contains_dim ? "true" : "false") << "}";
  }
  json << "}";
  std::printf("time-averaged NIS %.3f over %ld updates; 95 %% bounds [%.3f, %.3f] (chi2 %d dof): %s\n",
              nis.average_nis, nis.samples, nis.lower, nis.upper, ukf::kMeasurementDim,
              nis.within ? "consistent" : "OUTSIDE");
  std::printf("NIS shape: median %.2f (chi2 %.2f); above the chi2 95 %% point %.1f %% (5 %% expected), above the "
              "99.99 %% point %.2f %% (0.01 %% expected); the largest 1 %% of updates carry %.0f %% of the sum "
              "(4.5 %% for chi2)\n",
              shape.median, shape.chi2_median, 100.0 * shape.above_95, 100.0 * shape.above_9999,
              100.0 * shape.top_percent_share);
  if (boot) {
    std::printf("bootstrap over trials of the average (%ld trials, no distribution assumed): 95 %% interval [%.3f, %.3f], "
                "%.1fx the chi-square width; %s 3\n",
                boot->runs, boot->lower, boot->upper, (boot->upper - boot->lower) / (nis.upper - nis.lower),
                boot->contains_dim ? "contains" : "EXCLUDES");
  }
}

int RunStudy(const StudyOptions& o, const util::CommonOptions& common) {
  const fs::path out(o.out);
  fs::create_directories(out);
  const std::vector<fs::path> rec_dirs = RecordingDirs(o, common, out);
  const gp::LoadedModel loaded = gp::LoadModelFile(o.model);
  StudyFilter filter = FilterFor(o, loaded);
  estimator::EstimatorConfig& config = filter.config;
  const std::vector<fs::path> files = RecordingFiles(rec_dirs);
  std::string rec_names;
  for (const fs::path& d : rec_dirs) rec_names += (rec_names.empty() ? "" : ", ") + d.string();

  // Step 3: the estimator's core over every recording (at the tuned scale
  // with --tune-noise-scale).
  std::vector<StudyTrial> study;
  if (o.tune_noise_scale) {
    TunedScale tuned = TuneNoiseScale(files, *loaded.model, config);
    config.ukf.transition.variance_scale = tuned.scale;
    study = std::move(tuned.trials);
    std::printf("tune: process-noise scale %.4f (pass --process-noise-scale %.4f to the estimator; check it on "
                "recordings not used here)\n",
                config.ukf.transition.variance_scale, config.ukf.transition.variance_scale);
  } else {
    study = RunTrials(files, *loaded.model, config);
  }
  const std::vector<double> all_nis = FiniteNis(study);
  StudyTables tables = WriteTrials(study, out);
  if (tables.rocks.empty()) throw std::runtime_error("no usable episode in " + rec_names);

  std::ostringstream json;
  json << "{\n  \"model\": \"" << loaded.file_hash << "\",\n  \"prior_length_m\": " << Num(filter.prior_m)
       << ",\n  \"prior_sd_m\": " << Num(std::sqrt(config.initial_length_variance))
       << ",\n  \"length_range_m\": [" << Num(filter.domain.min_length_m) << ", " << Num(filter.domain.max_length_m)
       << "],\n  \"longest_trained_dl_m\": " << Num(filter.domain.max_dl_m) << ",\n  \"process_noise\": \""
       << o.noise_mode << "\",\n  \"target_noise\": \"" << o.target_noise << "\",\n  \"process_noise_scale\": "
       << Num(config.ukf.transition.variance_scale) << ",\n  \"process_noise_scale_tuned\": "
       << (o.tune_noise_scale ? "true" : "false") << ",\n  \"rocks\": [";
  WriteSteps(tables.rocks, out, json);
  WriteConsistency(tables, all_nis, out, json);
  json << ",\n  \"measurement_variance\": [" << Num(config.ukf.measurement_variance(0)) << ", "
       << Num(config.ukf.measurement_variance(1)) << ", " << Num(config.ukf.measurement_variance(2)) << "]\n}\n";
  std::ofstream(out / "summary.json", std::ios::trunc) << json.str();
  if (!o.no_plot) cli::RunPlotScript("lambda-study", "lambda_study.py", {out.string()});
  std::printf("lambda-study: %d trials -> %s\n", tables.trials, out.c_str());
  return 0;
}

const cli::Registrar kLambdaStudy{
    "lambda-study", "rock-length estimate over random forward motion on the simulator (paper Fig. 6)",
    [](CLI::App& sub, const util::CommonOptions& common) {
      auto o = std::make_shared<StudyOptions>();
      auto& c = o->config;
      sub.add_option("--model", o->model, "model file")->required()->check(CLI::ExistingFile);
      sub.add_option("--out", o->out, "output directory")->required();
      sub.add_option("--trials", o->trials, "trials per rock")->check(util::Positive())->capture_default_str();
      sub.add_option("--steps", o->steps, "random forward increments per trial")->check(util::Positive())
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "seed of the scenarios and motions (use one the model was not trained on)")
          ->capture_default_str();
      sub.add_option("--rocks", o->rocks, "rock ids")->delimiter(',')->capture_default_str();
      sub.add_option("--soil", o->soil, "flat | disturbed")->capture_default_str();
      sub.add_option("--recordings", o->recordings, "use the recordings in this directory instead of collecting (repeat to pool)")
          ->check(CLI::ExistingDirectory);
      sub.add_option("--collect-arg", o->collect_args, "extra `rockex collect` flag (repeat)");
      estimator::AddFilterOptions(sub, c);
      sub.add_option("--target-noise", o->target_noise,
                     "keep (the estimator default) | subtract (take the GP targets' 2R of mocap noise out of Q)")
          ->check(CLI::IsMember({"subtract", "keep"}))
          ->capture_default_str();
      sub.add_option("--process-noise", o->noise_mode, "weighted-mean (the estimator default) | mean-point (eq. 17 literally)")
          ->check(CLI::IsMember({"mean-point", "weighted-mean"}))
          ->capture_default_str();
      sub.add_flag("--tune-noise-scale", o->tune_noise_scale,
                   "fit --process-noise-scale (starting from its value) so that these recordings' NIS averages to 3, then report the study at it");
      sub.add_flag("--no-plot", o->no_plot, "CSVs and summary.json only");
      return [o, &common] { return RunStudy(*o, common); };
    }};

}  // namespace
