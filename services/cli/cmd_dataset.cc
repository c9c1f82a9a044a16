// rockex-cli-requires: rockex_cli_core
// `rockex dataset --in DIR --out D.csv`: the training dataset (one row per
// completed RELATIVE step, ARCHITECTURE.md "Dataset columns") from the MCAP
// recordings of `rockex collect` (services/cli/dataset_extract.h).
#include <iostream>

#include "cli/command.h"
#include "rig/step_sampler.h"
#include "rig/dataset.h"
#include "cli/dataset_extract.h"

namespace {
using namespace rockex;

struct DatasetOptions {
  std::vector<std::string> inputs;
  std::string out;
  double max_pose_gap_s = rig::kStepPoseToleranceS;
  std::string source;
  std::string stage;
  long min_rows = 1;
};

int RunDataset(const DatasetOptions& o) {
  std::vector<std::string> files;
  for (const auto& in : o.inputs) {
    if (std::filesystem::is_directory(in)) {
      for (auto& f : cli::RecordingFiles(in)) files.push_back(f);
    } else if (std::filesystem::is_regular_file(in)) {
      files.push_back(in);
    } else {
      std::cerr << "rockex dataset: error: no such file or directory: " << in << "\n";
      return util::kUsageError;
    }
  }
  if (files.empty()) {
    std::cerr << "rockex dataset: error: no .mcap files in the inputs\n";
    return util::kUsageError;
  }
  cli::ExtractOptions xo;
  xo.max_pose_gap_s = o.max_pose_gap_s;
  xo.command_source = o.source;
  xo.stage = o.stage;
  const cli::ExtractResult r = cli::ExtractDataset(files, xo);
  const auto& c = r.counts;
  std::cout << "files " << c.files << ", messages " << c.messages << ", relative commands " << c.relative_commands
            << ", completed " << c.completed << ", refused " << c.refused << ", incomplete " << c.incomplete << "\n"
            << "left out: lost tracking " << c.lost_tracking << ", no pose " << c.no_pose << ", no rock length "
            << c.no_rock_length << (o.stage.empty() ? "" : ", other stages " + std::to_string(c.other_stage))
            << ", undecodable messages " << c.undecodable << "\n"
            << "rows " << c.rows << "\n";
  if (static_cast<long>(c.rows) < o.min_rows) {
    std::cerr << "rockex dataset: error: " << c.rows << " rows, fewer than --min-rows " << o.min_rows << "\n";
    return 1;
  }
  rig::WriteDataset(r.dataset, o.out);
  std::cout << "wrote " << o.out << "\n";
  return 0;
}

const cli::Registrar kDataset{
    "dataset", "extract the training dataset CSV from collect's MCAP recordings",
    [](CLI::App& app, const util::CommonOptions&) {
      auto o = std::make_shared<DatasetOptions>();
      app.add_option("--in", o->inputs, "recording directories or .mcap files")->required();
      app.add_option("--out", o->out, "dataset CSV to write")->required();
      app.add_option("--max-pose-gap-s", o->max_pose_gap_s,
                     "a RockPose must be stamped this close to a step's start/end (rig clock, s; the estimator's rule, "
                     "rig/step_sampler.h)")
          ->check(util::Positive())
          ->capture_default_str();
      app.add_option("--source", o->source, "only commands whose source is this (e.g. collect); default: all");
      app.add_option("--stage", o->stage,
                     "only steps the controller decided in this stage (approach | engage | scoop): a campaign's "
                     "recordings, for learning from its own attempts");
      app.add_option("--min-rows", o->min_rows, "exit 1 when fewer rows come out")->capture_default_str();
      return [o] { return RunDataset(*o); };
    }};
}  // namespace
