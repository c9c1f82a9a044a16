// rockex-cli-requires: rockex_dds rockex_campaign
// `rockex campaign`: the paper's Table II on the simulator. Each trial resets
// the rig to a seeded scenario and runs the full stack of services as
// separate processes until the controller finishes; the verdict comes from
// ground truth. Writes trials.csv and summary.json, a progress line per trial.
// --parallel K runs K such rigs at once against one model server.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "campaign/plan.h"
#include "cli/campaign_runner.h"
#include "cli/command.h"
#include "cli/plot_script.h"
#include "dds/waitset.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct CampaignOptions {
  std::string condition = "train-rocks-flat";
  int trials = 20;
  std::string out = "runs/campaign";
  uint64_t seed = 1;
  cli::CampaignConfig run;
};

int RunCampaign(CampaignOptions o, const util::CommonOptions& common) {
  const campaign::Condition condition = campaign::ParseCondition(o.condition);
  if (o.run.model.empty() && !o.run.no_spawn) {
    // Both controllers act on the estimator's rock estimate, and the
    // estimator's transition is the GP model.
    std::fprintf(stderr, "rockex campaign: error: --model is needed (the estimator tracks the rock with it, for "
                         "either controller)\n");
    return util::kUsageError;
  }
  if (o.run.parallel > 1 && o.run.no_spawn) {
    std::fprintf(stderr, "rockex campaign: error: --parallel starts its own rigs; it cannot be used with --no-spawn\n");
    return util::kUsageError;
  }
  o.run.parallel = std::min(o.run.parallel, o.trials);
  o.run.log_root = (fs::path(o.out) / "logs").string();
  o.run.record_root = (fs::path(o.out) / "recordings").string();
  fs::create_directories(o.out);
  dds::Shutdown::Install();
  std::printf("campaign %s: ", o.condition.c_str());
  std::unique_ptr<cli::CampaignRunner> runner;
  try {
    runner = std::make_unique<cli::CampaignRunner>(o.run, common);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rockex campaign: error: %s\n", e.what());
    return 1;
  }
  const cli::RunSummary sum = runner->Run(condition, o.trials, o.seed, o.out);
  if (sum.exit_code != 0) return sum.exit_code;
  if (sum.ran == 0) return 1;
  const auto ci = campaign::Wilson95(sum.successes, sum.ran);
  // The success rate counts judged trials only: an aborted trial (a service
  // died) is not a controller failure; it is listed beside the rate.
  nlohmann::json summary{{"condition", o.condition}, {"controller", o.run.controller}, {"trials", sum.ran},
                         {"successes", sum.successes}, {"success_rate", static_cast<double>(sum.successes) / sum.ran},
                         {"wilson95", {ci.low, ci.high}}, {"aborted", sum.aborted},
                         {"aborted_services", sum.aborted_services}, {"trials_with_anomalies", sum.anomalous},
                         {"seed", o.seed}, {"model", o.run.model}, {"optimizer_args", o.run.optimizer_args},
                         {"rigs", runner->rig_names()}};
  std::ofstream(fs::path(o.out) / "summary.json") << summary.dump(2) << "\n";
  std::printf("\n%-24s %-9s %7s %9s %16s\n", "condition", "control", "trials", "success", "Wilson 95%");
  std::printf("%-24s %-9s %7d %9.2f     [%.2f, %.2f]\n", o.condition.c_str(), o.run.controller.c_str(), sum.ran,
              static_cast<double>(sum.successes) / sum.ran, ci.low, ci.high);
  if (sum.aborted > 0) std::printf("%d trial(s) aborted (a service died), not counted above\n", sum.aborted);
  if (sum.anomalous > 0) std::printf("%d trial(s) with anomalies: see the counters column of trials.csv\n", sum.anomalous);
  std::printf("wrote %s/trials.csv, %s/trajectories.csv and %s/summary.json\n", o.out.c_str(), o.out.c_str(),
              o.out.c_str());
  runner.reset();
  if (cli::RunPlotScript("campaign", "campaign_plot.py", {o.out})) {
    std::printf("figure: %s/fig8_trajectories.png\n", o.out.c_str());
  }
  return 0;
}

const cli::Registrar kCampaign{
    "campaign", "capture trials on the simulator with the full service stack (Table II)",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<CampaignOptions>();
      app.add_option("--condition", o->condition, "train-rocks-flat | other-rocks-flat | train-rocks-disturbed")
          ->capture_default_str();
      app.add_option("--trials", o->trials, "number of trials")->check(CLI::Range(1, 100000))->capture_default_str();
      app.add_option("--model", o->run.model, "trained model (model_server is started with it)");
      app.add_option("--out", o->out, "output directory")->capture_default_str();
      app.add_option("--controller", o->run.controller, "gp | scripted")->check(CLI::IsMember({"gp", "scripted"}))
          ->capture_default_str();
      app.add_option("--seed", o->seed, "campaign seed (scenarios are derived from it)")->capture_default_str();
      app.add_option("--trial-timeout", o->run.trial_timeout_s, "seconds per trial before it is failed")->capture_default_str();
      app.add_flag("--small", o->run.small_pit, "small fast pit (tests, quick demo)");
      app.add_option("--approach-offset-x", o->run.approach_offset_x_m, "x_rb the approach stops at (m)")
          ->capture_default_str();
      app.add_option("--rock-x", o->run.rock_x_m, "nominal rock x (m), jittered +-2 cm per trial (default: the pit's)");
      app.add_option("--r-s", o->run.capture_radius_m, "capture radius r_S (m): the scoop starts once r_R < r_S")
          ->check(util::Positive())
          ->capture_default_str();
      app.add_option("--optimizer-arg", o->run.optimizer_args,
                     "extra rockex-optimizer flag (repeat; --optimizer-arg=--phi-min=-0.5)");
      app.add_flag("--record", o->run.record, "also run the recorder (MCAP under OUT/recordings)");
      app.add_option("--cache-dir", o->run.cache_dir, "settled-soil cache directory for rig_sim");
      app.add_flag("--no-spawn", o->run.no_spawn, "use services already running on this domain/rig");
      app.add_option("--parallel", o->run.parallel,
                     "rigs at once (each its own simulator and services, one model server for all); the verdicts "
                     "are those of a sequential run")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_flag("--stop-on-fault", o->run.stop_on_fault,
                   "stop the campaign when a service dies (default: the trial is recorded as aborted, the "
                   "service restarted, and the campaign goes on)");
      return [o, &common] { return RunCampaign(*o, common); };
    }};
}  // namespace
