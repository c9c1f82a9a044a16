// rockex-cli-requires: rockex_dds rockex_campaign rockex_rig rockex_gp
// `rockex learn`: the controller learns from its own attempts (data
// aggregation in the DAgger sense). One set of running services (K rigs, one
// model server, a recorder per rig) for the whole run; per round:
//   1. learning trials on the round's learning seed (disjoint from the
//      evaluation seed), recorded;
//   2. evaluation trials on the evaluation seed with the same model: the
//      learning curve's point for this model size;
//   3. the ENGAGE steps of the round's learning recordings (`rockex dataset
//      --stage engage`) join the training set, the model is refit
//      (`rockex train`: hyperparameters re-optimised) and hot-swapped into the
//      running model server; no rig service is restarted.
// After the last round the final model is evaluated too.
// With --random-data BIG (a random collection larger than the last round's
// model), every evaluation point of a learned model with n rows gets its
// baseline in the same run: a model trained on the first n rows of BIG (same
// train flags), hot-swapped in, evaluated on the same seed and conditions,
// then the learned model is swapped back. So the two curves differ only in
// where the rows came from, not in how many (issue 16 §2).
// Writes learning.csv (round, source learned|random, rows, rate, Wilson
// interval per evaluation condition) and learning_curve.png; every round's
// campaigns, dataset and model under round-<r>/.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "campaign/plan.h"
#include "cli/campaign_runner.h"
#include "cli/command.h"
#include "cli/plot_script.h"
#include "cli/run_self.h"
#include "dds/waitset.h"
#include "gp/model_file.h"
#include "rig/dataset.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct LearnOptions {
  std::string data;                  // the random-collection dataset the first model was trained on
  std::string model;                 // that model
  std::string out;
  int rounds = 3;
  int trials_per_round = 10;
  int eval_trials = 10;
  std::vector<std::string> learn_conditions{"train-rocks-flat", "train-rocks-disturbed"};
  std::vector<std::string> eval_conditions{"train-rocks-flat", "train-rocks-disturbed"};
  uint64_t learn_seed = 5100;        // round r learns on seeds learn_seed + 100 r + condition index
  uint64_t seed = 31337;             // evaluation seed (as `reproduce table2`)
  int train_restarts = 1;
  std::vector<std::string> train_args;  // extra `rockex train` flags for every refit (e.g. --mean kinematic)
  std::string random_data;              // the random-collection baseline at the same sizes (optional)
  cli::CampaignConfig run;
};

std::set<fs::path> McapFiles(const std::vector<fs::path>& dirs) {
  std::set<fs::path> out;
  for (const auto& d : dirs) {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d, ec)) {
      if (e.is_regular_file() && e.path().extension() == ".mcap") out.insert(e.path());
    }
  }
  return out;
}

// `base` followed by `more`, more's episodes renumbered after base's (a
// round's learning episodes are numbered 1.. again).
rig::Dataset Concatenate(const rig::Dataset& base, const rig::Dataset& more) {
  if (more.size() == 0) return base;  // (an empty file has no episode columns: keep base's)
  rig::Dataset d;
  d.inputs.resize(base.size() + more.size(), 8);
  d.outputs.resize(base.size() + more.size(), 3);
  d.inputs << base.inputs, more.inputs;
  d.outputs << base.outputs, more.outputs;
  if (base.has_episodes() && more.has_episodes()) {
    std::int64_t offset = 0;
    for (auto e : base.episode) offset = std::max(offset, e);
    d.episode = base.episode;
    d.rock_id = base.rock_id;
    for (std::size_t i = 0; i < more.episode.size(); ++i) {
      d.episode.push_back(offset + more.episode[i]);
      d.rock_id.push_back(more.rock_id[i]);
    }
  }
  return d;
}

int RunLearn(LearnOptions o, const util::CommonOptions& common) {
  std::vector<campaign::Condition> learn, eval;
  try {
    for (const auto& c : o.learn_conditions) learn.push_back(campaign::ParseCondition(c));
    for (const auto& c : o.eval_conditions) eval.push_back(campaign::ParseCondition(c));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex learn: error: %s\n", e.what());
    return util::kUsageError;
  }
  const fs::path out(o.out);
  fs::create_directories(out);
  rig::Dataset data, random;
  long model_rows = 0;
  try {
    data = rig::ReadDataset(o.data);
    model_rows = static_cast<long>(gp::LoadModelFile(o.model).model->training_size());
    if (!o.random_data.empty()) {
      random = rig::ReadDataset(o.random_data);
      // The two curves share their first point only if BIG starts with --data.
      const Eigen::Index n = std::min(random.size(), data.size());
      if (random.size() < data.size() || random.inputs.topRows(n) != data.inputs.topRows(n)) {
        std::fprintf(stderr,
                     "rockex learn: warning: %s does not begin with the rows of %s: the random curve does not "
                     "start from the starting model\n",
                     o.random_data.c_str(), o.data.c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex learn: error: %s\n", e.what());
    return 1;
  }
  dds::Shutdown::Install();
  o.run.record = true;
  o.run.log_root = (out / "logs").string();
  o.run.record_root = (out / "recordings").string();
  std::unique_ptr<cli::CampaignRunner> runner;
  try {
    runner = std::make_unique<cli::CampaignRunner>(o.run, common);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex learn: error: %s\n", e.what());
    return 1;
  }
  std::ofstream curve(out / "learning.csv");
  curve << "round,source,model,model_rows,model_version,condition,trials,successes,success_rate,wilson_low,"
           "wilson_high,engage_rows_added\n";
  std::string model = fs::absolute(o.model).string();
  uint32_t version = 1;
  auto train = [&](const fs::path& data_csv, const fs::path& model_out, const fs::path& log) -> bool {
    std::vector<std::string> args{"train", "--data", data_csv.string(), "--out", model_out.string(), "--restarts",
                                  std::to_string(o.train_restarts)};
    args.insert(args.end(), o.train_args.begin(), o.train_args.end());
    if (cli::RunSelf(args, nullptr, "  ", log) == 0) return true;
    std::fprintf(stderr, "rockex learn: error: training failed (see %s)\n", log.c_str());
    return false;
  };
  // Evaluates the model the server holds now (`path`, `rows` rows) on every
  // evaluation condition; one learning.csv line per condition.
  auto evaluate_served = [&](int round, const char* source, const std::string& path, long rows, const fs::path& dir,
                             long added) -> bool {
    for (const auto c : eval) {
      std::printf("== round %d: evaluating the %ld-row %s model on %s (%d trials, seed %llu)\n", round, rows, source,
                  campaign::ToString(c).c_str(), o.eval_trials, static_cast<unsigned long long>(o.seed));
      std::fflush(stdout);
      const auto s = runner->Run(c, o.eval_trials, o.seed, dir / ("eval-" + campaign::ToString(c)));
      if (s.exit_code != 0 || s.ran == 0) return false;
      const auto ci = campaign::Wilson95(s.successes, s.ran);
      curve << round << "," << source << "," << path << "," << rows << "," << version << ","
            << campaign::ToString(c) << "," << s.ran << "," << s.successes << ","
            << static_cast<double>(s.successes) / s.ran << "," << ci.low << "," << ci.high << "," << added << "\n";
      curve.flush();
      std::printf("   %s: %d/%d = %.2f [%.2f, %.2f]\n", campaign::ToString(c).c_str(), s.successes, s.ran,
                  static_cast<double>(s.successes) / s.ran, ci.low, ci.high);
    }
    return true;
  };
  // The learned model's point, then (with --random-data, after round 0,
  // whose model is the random one) the random-collection model of the same
  // size, served in between and swapped back.
  auto evaluate = [&](int round, const fs::path& dir, long added) -> bool {
    if (!evaluate_served(round, "learned", model, model_rows, dir, added)) return false;
    if (random.size() == 0 || round == 0) return true;
    const fs::path rnd = dir / "random";
    fs::create_directories(rnd);
    const rig::Dataset head = rig::FirstRows(random, model_rows);
    if (head.size() < model_rows) {
      std::fprintf(stderr, "rockex learn: warning: %s has only %ld rows: its baseline is smaller than the %ld-row model\n",
                   o.random_data.c_str(), static_cast<long>(head.size()), model_rows);
    }
    rig::WriteDataset(head, (rnd / "dataset.csv").string());
    const std::string rmodel = fs::absolute(rnd / "model.pb").string();
    std::printf("== round %d: training the random-collection baseline on the first %ld rows of %s\n", round,
                static_cast<long>(head.size()), o.random_data.c_str());
    std::fflush(stdout);
    if (!train(rnd / "dataset.csv", rmodel, rnd / "train.log")) return false;
    std::string why;
    if (!runner->SwapModel(rmodel, version, why)) {
      std::fprintf(stderr, "rockex learn: error: hot swap: %s\n", why.c_str());
      return false;
    }
    if (!evaluate_served(round, "random", rmodel, static_cast<long>(head.size()), rnd, 0)) return false;
    if (!runner->SwapModel(model, version, why)) {
      std::fprintf(stderr, "rockex learn: error: hot swap back to %s: %s\n", model.c_str(), why.c_str());
      return false;
    }
    return true;
  };
  long added_last = 0;
  for (int r = 1; r <= o.rounds && !dds::Shutdown::Requested(); ++r) {
    const fs::path rdir = out / ("round-" + std::to_string(r));
    // 1. Learning trials, recorded.
    const auto before = McapFiles(runner->record_dirs());
    for (std::size_t i = 0; i < learn.size(); ++i) {
      const uint64_t seed = o.learn_seed + 100 * static_cast<uint64_t>(r) + i;
      std::printf("== round %d/%d: %d learning trials on %s (seed %llu)\n", r, o.rounds, o.trials_per_round,
                  campaign::ToString(learn[i]).c_str(), static_cast<unsigned long long>(seed));
      std::fflush(stdout);
      const auto s = runner->Run(learn[i], o.trials_per_round, seed, rdir / ("learn-" + campaign::ToString(learn[i])));
      if (s.exit_code != 0) return s.exit_code;
    }
    const auto after = McapFiles(runner->record_dirs());
    // 2. Evaluation of the model the round learned with (its trials also
    //    start new recording files, which closes the learning trials' last).
    if (!evaluate(r - 1, rdir, added_last)) return 1;
    // 3. Its ENGAGE steps join the data; refit; hot swap.
    std::vector<std::string> args{"dataset", "--stage", "engage", "--min-rows", "0", "--out",
                                  (rdir / "engage.csv").string(), "--in"};
    int files = 0;
    for (const auto& f : after) {
      if (!before.count(f)) {
        args.push_back(f.string());
        ++files;
      }
    }
    std::printf("== round %d/%d: the ENGAGE steps of %d recording files\n", r, o.rounds, files);
    if (files == 0 || cli::RunSelf(args, nullptr, "  ", rdir / "dataset.log") != 0) {
      std::fprintf(stderr, "rockex learn: error: no dataset from round %d's recordings (see %s)\n", r,
                   (rdir / "dataset.log").c_str());
      return 1;
    }
    rig::Dataset engage;
    try {
      engage = rig::ReadDataset((rdir / "engage.csv").string(), 0);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rockex learn: error: %s\n", e.what());
      return 1;
    }
    data = Concatenate(data, engage);
    added_last = static_cast<long>(engage.size());
    rig::WriteDataset(data, (rdir / "dataset.csv").string());
    const std::string next = fs::absolute(rdir / "model.pb").string();
    std::printf("== round %d/%d: training on %ld rows (%ld new ENGAGE rows)\n", r, o.rounds,
                static_cast<long>(data.size()), added_last);
    std::fflush(stdout);
    if (!train(rdir / "dataset.csv", next, rdir / "train.log")) return 1;
    std::string why;
    if (!runner->SwapModel(next, version, why)) {
      std::fprintf(stderr, "rockex learn: error: hot swap: %s\n", why.c_str());
      return 1;
    }
    model = next;
    model_rows = static_cast<long>(data.size());
    std::printf("== round %d/%d: model server now serves %s (version %u, %ld rows); no rig service restarted\n", r,
                o.rounds, model.c_str(), version, model_rows);
    std::fflush(stdout);
  }
  if (!evaluate(o.rounds, out / "final", added_last)) return 1;
  curve.close();
  runner.reset();
  std::printf("wrote %s/learning.csv\n", o.out.c_str());
  if (cli::RunPlotScript("learn", "learning_plot.py", {o.out})) {
    std::printf("figure: %s/learning_curve.png\n", o.out.c_str());
  }
  return 0;
}

const cli::Registrar kLearn{
    "learn", "learn from the controller's own attempts: rounds of trials, their ENGAGE steps added, refit, hot swap",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<LearnOptions>();
      app.add_option("--data", o->data, "the dataset the starting model was trained on")->required();
      app.add_option("--model", o->model, "the starting model (trained on --data)")->required();
      app.add_option("--out", o->out, "output directory")->required();
      app.add_option("--rounds", o->rounds, "learning rounds")->check(CLI::Range(1, 1000))->capture_default_str();
      app.add_option("--trials-per-round", o->trials_per_round, "learning trials per round and condition")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      app.add_option("--eval-trials", o->eval_trials, "evaluation trials per model and condition")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      app.add_option("--learn-conditions", o->learn_conditions, "conditions the learning trials run on")
          ->delimiter(',')
          ->capture_default_str();
      app.add_option("--eval-conditions", o->eval_conditions, "conditions of the evaluation")
          ->delimiter(',')
          ->capture_default_str();
      app.add_option("--learn-seed", o->learn_seed, "learning seeds: this + 100 * round + condition index")
          ->capture_default_str();
      app.add_option("--seed", o->seed, "evaluation seed (never a learning or tuning seed)")->capture_default_str();
      app.add_option("--train-restarts", o->train_restarts, "optimiser restarts per output per refit")
          ->capture_default_str();
      app.add_option("--train-arg", o->train_args, "extra rockex train flag for every refit (repeat; --train-arg=--mean "
                                                   "--train-arg=kinematic)");
      app.add_option("--random-data", o->random_data,
                     "a larger random collection: each learned model's baseline is trained on its first rows, as many "
                     "as the learned model has, and evaluated in the same run");
      app.add_option("--parallel", o->run.parallel, "rigs at once (one model server)")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_option("--controller", o->run.controller, "gp | scripted")->check(CLI::IsMember({"gp", "scripted"}))
          ->capture_default_str();
      app.add_flag("--small", o->run.small_pit, "small fast pit (tests, quick checks)");
      app.add_option("--cache-dir", o->run.cache_dir, "settled-soil cache directory for rig_sim");
      app.add_option("--optimizer-arg", o->run.optimizer_args, "extra rockex-optimizer flag (repeat)");
      app.add_option("--trial-timeout", o->run.trial_timeout_s, "seconds per trial before it is failed")
          ->capture_default_str();
      return [o, &common] {
        LearnOptions copy = *o;
        copy.run.model = copy.model;
        return RunLearn(copy, common);
      };
    }};
}  // namespace
