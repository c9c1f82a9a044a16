// rockex-cli-requires: rockex_campaign rockex_gp
// `rockex reproduce table2`: the paper's Table II in one command. Collects
// training data with a documented recipe (or takes --model), trains, then
// runs every condition for every controller variant, N trials per cell on an
// evaluation seed, each campaign through `rockex campaign` (K rigs at once,
// one model server), and writes the table (markdown and JSON: rates, Wilson
// intervals, failure reasons, per-rock rates, model hash and seeds) with a
// bar chart. Every step is a child `rockex` process whose progress lines are
// shown; a cell already complete in DIR is not run again (rerun to resume).
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "campaign/plan.h"
#include "campaign/table.h"
#include "cli/command.h"
#include "cli/plot_script.h"
#include "cli/run_self.h"
#include "gp/model_file.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// A row of the table: a controller and the campaign flags that make it, and
// when train_args is not empty its own model: trained with those extra
// `rockex train` flags on the same dataset as the table's model; or, with
// model_path, a model given as a file (one `rockex learn` made, say: then the
// row is not trained on the table's data alone, and the table says so).
struct Variant {
  std::string name;
  std::string controller;           // rockex campaign --controller
  std::vector<std::string> args;    // more rockex campaign flags
  std::string description;
  std::vector<std::string> train_args;
  std::string model_path;
};

// The variants known by name. "paper" is the paper's method and is always
// a row, so every other row is measured against it.
const std::vector<Variant>& KnownVariants() {
  static const std::vector<Variant> v{
      {"paper", "gp", {}, "the paper's controller: argmin J (eq. 20-22) each step, one step ahead, random data", {}, {}},
      {"scripted", "scripted", {}, "the scripted push (the Fig. 1 heuristic): straight ahead, then the scoop", {}, {}},
      {"dl-min", "gp", {"--optimizer-arg=--dl-min=0.005"},
       "the paper's controller, the bucket always advancing (dL_b >= 5 mm)", {}, {}},
      {"horizon2", "gp", {"--optimizer-arg=--horizon=2"}, "look-ahead over 2 steps, the first move applied", {}, {}},
      {"horizon3", "gp", {"--optimizer-arg=--horizon=3"}, "look-ahead over 3 steps, the first move applied", {}, {}},
      {"kinematic", "gp", {},
       "the paper's controller on a model with the bucket-kinematic prior mean (the GPs learn the rock's motion "
       "relative to 'the rock stays put'; same data, trained with --mean bucket_kinematic)",
       {"--mean", "bucket_kinematic"}, {}},
      {"kinematic-h2", "gp", {"--optimizer-arg=--horizon=2"},
       "kinematic, with the look-ahead over 2 steps", {"--mean", "bucket_kinematic"}, {}},
      {"zw4", "gp", {"--optimizer-arg=--z-weight=4"},
       "the paper's controller with z_rb weighted 4x in J and in the capture test (a rock above or below the "
       "capture point is farther than one ahead of it)", {}, {}},
      {"kinematic-zw4", "gp", {"--optimizer-arg=--z-weight=4"}, "kinematic and zw4 together",
       {"--mean", "bucket_kinematic"}, {}},
      {"align-z", "gp", {"--optimizer-arg=--scoop-align-z=1"},
       "the paper's controller, the scoop's first move also bringing the capture point to the rock's estimated "
       "height (the capture test looks at r_R only)", {}, {}},
      {"dth02", "gp", {"--optimizer-arg=--dtheta-min=-0.02"},
       "the paper's controller with the lip's downward tilt limited to 0.02 rad per step (dtheta_b >= -0.02 rad, "
       "against -0.05): ENGAGE dives less under a rock on a mound, so the scoop takes in less soil", {}, {}},
      {"lift4", "gp", {"--optimizer-arg=--scoop-lift-above=0.04"},
       "the paper's controller, the scoop beginning with a straight lift to z_rb = 0.02 m when the capture-time "
       "rock is more than 0.04 m above the capture point", {}, {}},
  };
  return v;
}

struct ReproduceOptions {
  std::string what;
  std::string out;
  int trials = 50;
  int parallel = 2;
  std::string model;                 // given: no collection, no training
  std::string data;                  // the dataset of --model, for variants that train their own model
  // The collection recipe (issue 16: 1500 rows of random motion on the two
  // training rocks gave the best flat-soil rates measured so far).
  int rows = 1500;
  int steps_per_episode = 25;
  uint64_t collect_seed = 9091;
  int train_restarts = 2;
  // Evaluation seed: never used for tuning (tuning used 1, 5, 77 and 2026).
  uint64_t seed = 31337;
  std::vector<std::string> variants{"paper", "scripted"};
  std::vector<std::string> custom_variants;  // NAME=CONTROLLER[,campaign flag...]
  std::vector<std::string> conditions{"train-rocks-flat", "other-rocks-flat", "train-rocks-disturbed"};
  bool small_pit = false;
  std::vector<std::string> campaign_args;
};

std::string ReadFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// The variants asked for, in order, "paper" first whether asked or not.
std::vector<Variant> SelectVariants(const ReproduceOptions& o) {
  std::map<std::string, Variant> all;
  for (const auto& v : KnownVariants()) all[v.name] = v;
  for (const auto& def : o.custom_variants) {
    const auto eq = def.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--variant '" + def + "': NAME=CONTROLLER[,FLAG...]");
    Variant v{def.substr(0, eq), "", {}, "custom: " + def.substr(eq + 1), {}, {}};
    std::stringstream ss(def.substr(eq + 1));
    std::string item;
    std::getline(ss, v.controller, ',');
    if (v.controller != "gp" && v.controller != "scripted") {
      throw std::invalid_argument("--variant '" + def + "': controller must be gp or scripted");
    }
    while (std::getline(ss, item, ',')) {
      if (item.rfind("train:", 0) == 0) {
        v.train_args.push_back(item.substr(6));
      } else if (item.rfind("model:", 0) == 0) {
        v.model_path = item.substr(6);
        if (v.model_path.empty()) throw std::invalid_argument("--variant '" + def + "': model: needs a file");
      } else {
        v.args.push_back(item);
      }
    }
    if (!v.model_path.empty() && !v.train_args.empty()) {
      throw std::invalid_argument("--variant '" + def + "': give model: or train: flags, not both");
    }
    all[v.name] = v;
  }
  std::vector<Variant> out{all.at("paper")};
  for (const auto& name : o.variants) {
    if (name == "paper") continue;
    const auto it = all.find(name);
    if (it == all.end()) throw std::invalid_argument("unknown variant '" + name + "' (see --help, or define it with --variant)");
    out.push_back(it->second);
  }
  for (const auto& def : o.custom_variants) {
    const std::string name = def.substr(0, def.find('='));
    bool listed = false;
    for (const auto& v : out) listed = listed || v.name == name;
    if (!listed) out.push_back(all.at(name));
  }
  return out;
}

int RunReproduce(const ReproduceOptions& o, const util::CommonOptions& common) {
  std::vector<Variant> variants;
  std::vector<campaign::Condition> conditions;
  try {
    variants = SelectVariants(o);
    for (const auto& c : o.conditions) conditions.push_back(campaign::ParseCondition(c));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex reproduce: error: %s\n", e.what());
    return util::kUsageError;
  }
  const fs::path out(o.out);
  fs::create_directories(out / "logs");
  const fs::path cache = out / "soil-cache";
  int own_models = 0;
  for (const auto& v : variants) own_models += v.train_args.empty() ? 0 : 1;
  const int total_steps =
      (o.model.empty() ? 3 : 0) + own_models + static_cast<int>(variants.size() * conditions.size());
  int step = 0;
  auto banner = [&](const std::string& what) {
    std::printf("== %d/%d %s\n", ++step, total_steps, what.c_str());
    std::fflush(stdout);
  };

  // 1. The model.
  std::string model = o.model;
  std::string dataset_csv = o.data;
  nlohmann::json recipe;
  if (model.empty()) {
    dataset_csv = (out / "data" / "dataset.csv").string();
    const int episodes = (o.rows + o.steps_per_episode - 1) / o.steps_per_episode;
    recipe = {{"rows_asked", o.rows},        {"episodes", episodes}, {"steps_per_episode", o.steps_per_episode},
              {"rocks", "train_small,train_large"}, {"soil", "flat"}, {"collect_seed", o.collect_seed},
              {"train_restarts", o.train_restarts}};
    const fs::path data = out / "data";
    const fs::path dataset = data / "dataset.csv";
    model = (out / "model.pb").string();
    if (!fs::exists(model)) {
      banner("collecting " + std::to_string(episodes) + " episodes of " + std::to_string(o.steps_per_episode) +
             " random bucket motions on the two training rocks (seed " + std::to_string(o.collect_seed) + ")");
      fs::remove_all(data / "recordings");
      std::vector<std::string> collect{"collect", "--episodes", std::to_string(episodes), "--steps",
                                       std::to_string(o.steps_per_episode), "--rocks", "train_small,train_large",
                                       "--out", (data / "recordings").string(), "--seed", std::to_string(o.collect_seed),
                                       "--spawn-rig", "--sim-arg=--cache-dir=" + cache.string()};
      if (o.small_pit) collect.push_back("--sim-small");
      if (cli::RunSelf(collect, &common, "  ", out / "logs" / "collect.log") != 0) {
        std::fprintf(stderr, "rockex reproduce: error: collection failed (see %s)\n", (out / "logs").c_str());
        return 1;
      }
      banner("extracting the dataset");
      if (cli::RunSelf({"dataset", "--in", (data / "recordings").string(), "--out", dataset.string()}, &common,
                       "  ", out / "logs" / "dataset.log") != 0) {
        std::fprintf(stderr, "rockex reproduce: error: dataset extraction failed\n");
        return 1;
      }
      banner("training the GP");
      if (cli::RunSelf({"train", "--data", dataset.string(), "--out", model, "--restarts", std::to_string(o.train_restarts)},
                       &common, "  ", out / "logs" / "train.log") != 0) {
        std::fprintf(stderr, "rockex reproduce: error: training failed\n");
        return 1;
      }
    } else {
      std::printf("using %s from an earlier run (delete it to collect and train again)\n", model.c_str());
      step += 3;
    }
  }
  gp::LoadedModel loaded;
  try {
    loaded = gp::LoadModelFile(model);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex reproduce: error: model %s: %s\n", model.c_str(), e.what());
    return 1;
  }
  const long model_rows = static_cast<long>(loaded.model->training_size());

  // 1b. The variants' own models: the same dataset, their train flags.
  std::map<std::string, std::string> variant_model;        // variant -> model file
  std::map<std::string, std::string> variant_model_hash;   // variant -> file hash
  for (const auto& v : variants) {
    variant_model[v.name] = model;
    variant_model_hash[v.name] = loaded.file_hash;
    if (!v.model_path.empty()) {
      try {
        variant_model_hash[v.name] = gp::LoadModelFile(v.model_path).file_hash;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rockex reproduce: error: %s's model %s: %s\n", v.name.c_str(), v.model_path.c_str(),
                     e.what());
        return 1;
      }
      variant_model[v.name] = fs::absolute(v.model_path).string();
      continue;
    }
    if (v.train_args.empty()) continue;
    if (dataset_csv.empty()) {
      std::fprintf(stderr, "rockex reproduce: error: variant %s trains its own model: give --data (the dataset of --model)\n",
                   v.name.c_str());
      return util::kUsageError;
    }
    fs::create_directories(out / "models");
    // Named for its train flags, so rows with the same flags share one model.
    std::string stem;
    for (const auto& a : v.train_args) {
      for (const char ch : a) {
        if (std::isalnum(static_cast<unsigned char>(ch)) || ch == '.') {
          stem += ch;
        } else if (!stem.empty() && stem.back() != '_') {
          stem += '_';
        }
      }
      if (!stem.empty() && stem.back() != '_') stem += '_';
    }
    while (!stem.empty() && stem.back() == '_') stem.pop_back();
    const std::string own = (out / "models" / (stem + ".pb")).string();
    if (!fs::exists(own)) {
      std::string flags;
      for (const auto& a : v.train_args) flags += " " + a;
      banner("training the model of " + v.name + " on the same dataset (train" + flags + ")");
      std::vector<std::string> train{"train", "--data", dataset_csv, "--out", own, "--restarts",
                                     std::to_string(o.train_restarts)};
      train.insert(train.end(), v.train_args.begin(), v.train_args.end());
      if (cli::RunSelf(train, &common, "  ", out / "logs" / ("train-" + v.name + ".log")) != 0) {
        std::fprintf(stderr, "rockex reproduce: error: training %s's model failed\n", v.name.c_str());
        return 1;
      }
    } else {
      ++step;
      std::printf("%s's model: %s (trained earlier)\n", v.name.c_str(), own.c_str());
    }
    try {
      variant_model_hash[v.name] = gp::LoadModelFile(own).file_hash;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rockex reproduce: error: model %s: %s\n", own.c_str(), e.what());
      return 1;
    }
    variant_model[v.name] = own;
  }

  // 2. Every cell.
  nlohmann::json cells = nlohmann::json::array();
  std::map<std::pair<std::string, std::string>, campaign::CellSummary> table;
  std::map<std::pair<std::string, std::string>, std::vector<campaign::TrialOutcome>> outcomes;
  std::map<std::pair<std::string, std::string>, std::vector<campaign::TrialDifference>> differs;  // from paper's row
  for (const auto& v : variants) {
    for (const auto c : conditions) {
      const std::string cname = campaign::ToString(c);
      const fs::path dir = out / "cells" / v.name / cname;
      const fs::path summary = dir / "summary.json";
      bool complete = false;
      if (fs::exists(summary)) {
        const auto s = nlohmann::json::parse(ReadFile(summary), nullptr, false);
        complete = !s.is_discarded() && s.value("trials", 0) + s.value("aborted", 0) == o.trials &&
                   s.value("seed", uint64_t{0}) == o.seed && s.value("model", std::string()) == variant_model[v.name];
      }
      if (complete) {
        ++step;
        std::printf("%s / %s: complete in %s, not run again\n", v.name.c_str(), cname.c_str(), dir.c_str());
      } else {
        banner(v.name + " on " + cname + ": " + std::to_string(o.trials) + " trials, " + std::to_string(o.parallel) +
               " rigs at once");
        std::vector<std::string> args{"campaign", "--condition", cname, "--trials", std::to_string(o.trials),
                                      "--model", variant_model[v.name], "--controller", v.controller, "--seed", std::to_string(o.seed),
                                      "--parallel", std::to_string(o.parallel), "--out", dir.string(),
                                      "--cache-dir", cache.string()};
        if (o.small_pit) args.push_back("--small");
        args.insert(args.end(), v.args.begin(), v.args.end());
        args.insert(args.end(), o.campaign_args.begin(), o.campaign_args.end());
        if (cli::RunSelf(args, &common, "  ", out / "logs" / (v.name + "-" + cname + ".log")) != 0) {
          std::fprintf(stderr, "rockex reproduce: error: campaign %s / %s failed (see %s/logs)\n", v.name.c_str(),
                       cname.c_str(), dir.c_str());
          return 1;
        }
      }
      campaign::CellSummary cell;
      try {
        outcomes[{v.name, cname}] = campaign::ParseTrialsCsv(ReadFile(dir / "trials.csv"), (dir / "trials.csv").string());
        cell = campaign::Summarize(outcomes[{v.name, cname}]);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "rockex reproduce: error: %s\n", e.what());
        return 1;
      }
      table[{v.name, cname}] = cell;
      // Same seed, same scenarios: the trials whose verdict differs from the paper's row.
      nlohmann::json differ = nlohmann::json::array();
      if (v.name != "paper") {
        differs[{v.name, cname}] = campaign::DifferingTrials(outcomes[{"paper", cname}], outcomes[{v.name, cname}]);
        for (const auto& d : differs[{v.name, cname}]) {
          differ.push_back({{"trial", d.a.trial}, {"rock_id", d.a.rock_id}, {"paper", campaign::FormatVerdict(d.a)},
                            {v.name, campaign::FormatVerdict(d.b)}});
        }
      }
      nlohmann::json failures = nlohmann::json::object(), rocks = nlohmann::json::object();
      for (const auto& [why, n] : cell.failures) failures[why] = n;
      for (const auto& [rock, r] : cell.per_rock) {
        const auto ci = campaign::Wilson95(r.successes, r.trials);
        rocks[rock] = {{"trials", r.trials}, {"successes", r.successes}, {"wilson95", {ci.low, ci.high}}};
      }
      cells.push_back({{"variant", v.name},
                       {"condition", cname},
                       {"trials", cell.trials},
                       {"successes", cell.successes},
                       {"success_rate", cell.rate()},
                       {"wilson95", {cell.wilson.low, cell.wilson.high}},
                       {"aborted", cell.aborted},
                       {"failures", failures},
                       {"per_rock", rocks},
                       {"paper_rate", campaign::PaperRate(c)},
                       {"seed", o.seed},
                       {"model_hash", variant_model_hash[v.name]},
                       {"differs_from_paper", differ},
                       {"dir", dir.string()}});
    }
  }

  // 3. The table.
  nlohmann::json vjson = nlohmann::json::array();
  for (const auto& v : variants) {
    vjson.push_back({{"name", v.name}, {"controller", v.controller}, {"campaign_args", v.args},
                     {"train_args", v.train_args}, {"model", variant_model[v.name]},
                     {"model_hash", variant_model_hash[v.name]}, {"description", v.description}});
  }
  const nlohmann::json doc{{"trials_per_cell", o.trials}, {"evaluation_seed", o.seed}, {"parallel", o.parallel},
                           {"small_pit", o.small_pit}, {"model", model}, {"model_hash", loaded.file_hash},
                           {"model_rows", model_rows}, {"recipe", recipe}, {"variants", vjson}, {"cells", cells}};
  std::ofstream(out / "table.json") << doc.dump(2) << "\n";

  std::ostringstream md;
  md << "# Table II analog\n\n"
     << o.trials << " trials per cell, evaluation seed " << o.seed << (o.small_pit ? ", small pit" : ", full pit")
     << ", model " << loaded.file_hash << " (" << model_rows << " rows). Success rate (successes/trials) "
     << "[Wilson 95 %].\n\n| condition |";
  for (const auto& v : variants) md << " " << v.name << " |";
  md << " paper (reported) |\n|---|";
  for (std::size_t i = 0; i < variants.size(); ++i) md << "---|";
  md << "---|\n";
  for (const auto c : conditions) {
    const std::string cname = campaign::ToString(c);
    md << "| " << cname << " |";
    for (const auto& v : variants) md << " " << campaign::FormatCell(table[{v.name, cname}]) << " |";
    char paper[16];
    std::snprintf(paper, sizeof paper, "%.2f", campaign::PaperRate(c));
    md << " " << paper << " |\n";
  }
  md << "\nVariants:\n\n";
  for (const auto& v : variants) {
    md << "- **" << v.name << "**: " << v.description;
    if (!v.train_args.empty()) md << " (its own model " << variant_model_hash[v.name] << ")";
    if (!v.model_path.empty()) {
      md << " (the given model " << variant_model[v.name] << ", " << variant_model_hash[v.name]
         << ": not trained on this table's data alone)";
    }
    md << "\n";
  }
  md << "\nFailures per cell (reason: trials):\n\n";
  for (const auto& v : variants) {
    for (const auto c : conditions) {
      const auto& cell = table[{v.name, campaign::ToString(c)}];
      md << "- " << v.name << " / " << campaign::ToString(c) << ":";
      if (cell.failures.empty()) md << " none";
      for (const auto& [why, n] : cell.failures) md << " " << why << ": " << n << ";";
      md << " per rock:";
      for (const auto& [rock, r] : cell.per_rock) md << " " << rock << " " << r.successes << "/" << r.trials;
      if (cell.aborted > 0) md << "; " << cell.aborted << " aborted (not counted)";
      md << "\n";
    }
  }
  if (variants.size() > 1) md << "\nTrials that differ from the paper's row (same seed, so the same scenario; S = captured):\n\n```\n";
  for (const auto& v : variants) {
    if (v.name == "paper") continue;
    for (const auto c : conditions) {
      const std::string cname = campaign::ToString(c);
      const auto& diffs = differs[{v.name, cname}];
      int paper_only = 0;
      for (const auto& d : diffs) paper_only += d.a.success ? 1 : 0;
      md << "== " << cname << ": paper " << table[{"paper", cname}].successes << "/" << table[{"paper", cname}].trials
         << "  " << v.name << " " << table[{v.name, cname}].successes << "/" << table[{v.name, cname}].trials
         << "; differ in " << diffs.size() << ": paper only " << paper_only << ", " << v.name << " only "
         << diffs.size() - paper_only << "\n";
      for (const auto& d : diffs) {
        md << "  trial " << d.a.trial << " " << d.a.rock_id << ": paper: " << campaign::FormatVerdict(d.a) << " | "
           << v.name << ": " << campaign::FormatVerdict(d.b) << "\n";
      }
    }
  }
  if (variants.size() > 1) md << "```\n";
  std::ofstream(out / "table.md") << md.str();
  std::printf("\n%s\nwrote %s/table.md and %s/table.json\n", md.str().c_str(), o.out.c_str(), o.out.c_str());
  if (cli::RunPlotScript("reproduce", "table2_plot.py", {o.out})) {
    std::printf("figure: %s/table2.png\n", o.out.c_str());
  }
  return 0;
}

const cli::Registrar kReproduce{
    "reproduce", "reproduce a result of the paper in one command: table2 (collect, train, every campaign, the table)",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<ReproduceOptions>();
      std::string known;
      for (const auto& v : KnownVariants()) known += "\n  " + v.name + ": " + v.description;
      app.add_option("what", o->what, "table2")->required()->check(CLI::IsMember({"table2"}));
      app.add_option("--out", o->out, "output directory (rerun with the same flags to resume)")->required();
      app.add_option("--trials", o->trials, "trials per cell")->check(CLI::Range(1, 100000))->capture_default_str();
      app.add_option("--parallel", o->parallel, "rigs at once per campaign (one model server)")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_option("--model", o->model, "a trained model: skip collection and training");
      app.add_option("--data", o->data,
                     "with --model: its dataset CSV, on which variants with their own model (train: flags) are trained");
      app.add_option("--rows", o->rows, "collection recipe: training rows (random motions)")
          ->check(CLI::Range(20, 1000000))
          ->capture_default_str();
      app.add_option("--steps-per-episode", o->steps_per_episode, "collection recipe: motions per episode")
          ->check(CLI::Range(1, 1000))
          ->capture_default_str();
      app.add_option("--collect-seed", o->collect_seed, "collection recipe: seed")->capture_default_str();
      app.add_option("--train-restarts", o->train_restarts, "optimiser restarts per output")->capture_default_str();
      app.add_option("--seed", o->seed, "evaluation campaign seed (never one used for tuning)")->capture_default_str();
      app.add_option("--variants", o->variants, "rows besides 'paper' (always a row):" + known)
          ->delimiter(',')
          ->capture_default_str();
      app.add_option("--variant", o->custom_variants,
                     "define a row: NAME=CONTROLLER[,campaign flag...][,train:train flag...] (repeat), e.g. "
                     "look=gp,--optimizer-arg=--horizon=2; a train: flag gives the row its own model, trained on "
                     "the same dataset with that rockex train flag (kin=gp,train:--mean=bucket_kinematic); model:FILE gives it a model "
                     "file instead (learned=gp,model:learn/final.pb)");
      app.add_option("--conditions", o->conditions, "conditions (rows of the table)")->delimiter(',')->capture_default_str();
      app.add_flag("--small", o->small_pit, "the small fast pit (tests, quick checks)");
      app.add_option("--campaign-arg", o->campaign_args, "extra rockex campaign flag for every cell (repeat)");
      return [o, &common] { return RunReproduce(*o, common); };
    }};
}  // namespace
