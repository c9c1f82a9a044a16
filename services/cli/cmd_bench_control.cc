// rockex-cli-requires: rockex_dds rockex_gp rockex_model_client rockex_control
// `rockex bench-control --model M.pb [--model M2.pb ...] [--horizons 1,2,3]`:
// the capture controller's step time — one LookaheadPlanner::Plan (H = 1:
// CaptureOptimizer::Optimize, argmin J of eq. 20; H > 1: the receding-horizon
// search of control/lookahead.h), estimate in, command out — with the model
// in process and through a model server in another process, for every
// horizon in the same run (interleaved state by state, so a load change on
// the machine hits every horizon alike), with the ratios to H = 1, model
// round trips and rows per step. States are drawn over the model's training
// range (the ENGAGE region). With `--security DIR` the model-server side
// runs twice, plain and with DDS Security, and prints secure/plain ratios.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

#include <nlohmann/json.hpp>

#include "util/percentile.h"
#include "cli/command.h"
#include "cli/self_path.h"
#include "control/lookahead.h"
#include "gp/model_file.h"
#include "model_client/remote_predictor.h"
#include "util/process.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

struct Options {
  std::vector<std::string> models;
  std::vector<int> horizons = {1, 2, 3};
  int steps = 100;
  bool json = false;
};

using util::Percentile;

struct Side {
  std::vector<double> ms;
  long round_trips = 0, rows = 0;
  int failures = 0;
};

// One planner per horizon on one predictor.
struct Planners {
  Planners(gp::BatchPredictor& predictor, const control::StateDomain& domain, const std::vector<int>& horizons) {
    control::OptimizerConfig cfg;
    cfg.domain = domain;
    optimizer = std::make_unique<control::CaptureOptimizer>(predictor, cfg);
    for (int h : horizons) {
      control::LookaheadConfig lc;
      lc.horizon = h;
      planners.push_back(std::make_unique<control::LookaheadPlanner>(*optimizer, lc));
    }
  }
  std::unique_ptr<control::CaptureOptimizer> optimizer;
  std::vector<std::unique_ptr<control::LookaheadPlanner>> planners;
};

// sides[h] gets the step times of planners[h], state by state in turn.
void Measure(Planners& p, const std::vector<ukf::RockState>& states, std::vector<Side>& sides) {
  sides.resize(p.planners.size());
  for (const auto& x : states) {
    for (std::size_t h = 0; h < p.planners.size(); ++h) {
      const auto a = std::chrono::steady_clock::now();
      const control::LookaheadResult r = p.planners[h]->Plan(x);
      sides[h].ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
      sides[h].round_trips += r.step.predict_calls;
      sides[h].rows += r.step.evaluations;
      if (!r.step.ok) ++sides[h].failures;
    }
  }
}

// The step times through a model server in another process (`secure`: both
// with DDS Security, the server as compute/model_server, this client as the
// PKI's bench identity; else both plain, whatever ROCKEX_SECURITY says);
// false when the server did not come up.
bool Remote(const std::string& model, const Options& o, const util::CommonOptions& common,
            const control::StateDomain& domain, const std::vector<ukf::RockState>& states, bool secure,
            std::vector<Side>& far, std::vector<int>& max_calls) {
  const std::string server_bin = cli::ServiceBinary("model_server").string();
  util::Process server({server_bin, "--model", model, "--server-id", "bench-control", "--domain",
                        std::to_string(common.domain), "--log-level", "warn", "--security",
                        secure ? common.security : std::string()});
  std::optional<dds::SecurityIdentity> identity;
  if (secure) identity = dds::ProcessSecurity();
  dds::Participant p(common.domain, common.dds_config, identity);
  model_client::RemotePredictor remote(p, {2000ms, "bench-control", false});
  if (!remote.WaitForServer(30s)) {
    std::fprintf(stderr, "rockex bench-control: error: %s model server did not come up for %s\n",
                 secure ? "secure" : "plain", model.c_str());
    return false;
  }
  Planners served(remote, domain, o.horizons);
  std::vector<Side> warm;
  Measure(served, {states.begin(), states.begin() + std::min<int>(5, o.steps)}, warm);
  Measure(served, states, far);
  max_calls.clear();
  for (const auto& planner : served.planners) max_calls.push_back(planner->max_predict_calls());
  server.Signal(SIGTERM);
  server.Wait(5s);
  return true;
}

// The figures of one model file, or nullopt when its server did not come up.
std::optional<nlohmann::json> BenchModel(const std::string& model, const Options& o, const util::CommonOptions& common,
                                         int& failures) {
  const gp::LoadedModel loaded = gp::LoadModelFile(model);
  control::StateDomain domain;
  for (int d = 0; d < ukf::kStateDim; ++d) {
    domain.min(d) = loaded.input_min(d);
    domain.max(d) = loaded.input_max(d);
  }
  std::mt19937 rng(7);
  std::vector<ukf::RockState> states(static_cast<std::size_t>(o.steps));
  for (auto& x : states) {
    for (int d = 0; d < ukf::kStateDim; ++d) {
      std::uniform_real_distribution<double> u(domain.min(d), domain.max(d));
      x(d) = u(rng);
    }
  }
  std::vector<Side> local, far;
  Planners in_process(*loaded.model, domain, o.horizons);
  Measure(in_process, states, local);

  std::vector<int> max_calls;
  if (!Remote(model, o, common, domain, states, false, far, max_calls)) return std::nullopt;
  std::vector<Side> secure;
  if (!common.security.empty() && !Remote(model, o, common, domain, states, true, secure, max_calls)) return std::nullopt;

  const double n = static_cast<double>(o.steps);
  nlohmann::json rows = nlohmann::json::array();
  const double base_p50 = std::max(1e-9, Percentile(far[0].ms, 0.5)), base_p99 = std::max(1e-9, Percentile(far[0].ms, 0.99));
  for (std::size_t h = 0; h < o.horizons.size(); ++h) {
    failures += local[h].failures + far[h].failures;
    rows.push_back({{"horizon", o.horizons[h]},
                    {"local_p50_ms", Percentile(local[h].ms, 0.5)},
                    {"local_p99_ms", Percentile(local[h].ms, 0.99)},
                    {"remote_p50_ms", Percentile(far[h].ms, 0.5)},
                    {"remote_p99_ms", Percentile(far[h].ms, 0.99)},
                    {"remote_p50_over_h1", Percentile(far[h].ms, 0.5) / base_p50},
                    {"remote_p99_over_h1", Percentile(far[h].ms, 0.99) / base_p99},
                    {"round_trips_per_step", far[h].round_trips / n},
                    {"max_round_trips", max_calls[h]},
                    {"rows_per_step", far[h].rows / n},
                    {"failures", local[h].failures + far[h].failures}});
    if (!secure.empty()) {
      failures += secure[h].failures;
      const double sp50 = Percentile(secure[h].ms, 0.5), sp99 = Percentile(secure[h].ms, 0.99);
      rows.back()["secure_remote_p50_ms"] = sp50;
      rows.back()["secure_remote_p99_ms"] = sp99;
      rows.back()["secure_over_plain_p50"] = sp50 / std::max(1e-9, Percentile(far[h].ms, 0.5));
      rows.back()["secure_over_plain_p99"] = sp99 / std::max(1e-9, Percentile(far[h].ms, 0.99));
    }
  }
  return nlohmann::json{{"model", model}, {"training_size", loaded.model->training_size()}, {"rows", rows}};
}

int Run(const Options& o, const util::CommonOptions& common) {
  if (o.horizons.empty() || o.horizons[0] != 1) {
    std::fprintf(stderr, "rockex bench-control: error: --horizons must start with 1 (the ratios are to H = 1)\n");
    return util::kUsageError;
  }
  int failures = 0;
  nlohmann::json all = nlohmann::json::array();
  for (const std::string& m : o.models) {
    const auto j = BenchModel(m, o, common, failures);
    if (!j) return 1;
    all.push_back(*j);
  }
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"steps", o.steps}, {"models", all}, {"failures", failures}}.dump().c_str());
    return failures == 0 ? 0 : 1;
  }
  std::printf("control step (estimate -> command; H = 1: argmin J, H > 1: look-ahead), %d states per row\n", o.steps);
  for (const auto& m : all) {
    std::printf("N=%lld (%s)\n", m["training_size"].get<long long>(), m["model"].get<std::string>().c_str());
    std::printf("  H  in process p50 / p99 ms   model server p50 / p99 ms   server / H=1 p50  p99   "
                "round trips/step (max)  rows/step\n");
    for (const auto& r : m["rows"]) {
      std::printf("  %d  %8.2f / %8.2f       %8.2f / %8.2f           %5.2f  %5.2f    %5.2f (%d)           %6.0f\n",
                  r["horizon"].get<int>(), r["local_p50_ms"].get<double>(), r["local_p99_ms"].get<double>(),
                  r["remote_p50_ms"].get<double>(), r["remote_p99_ms"].get<double>(),
                  r["remote_p50_over_h1"].get<double>(), r["remote_p99_over_h1"].get<double>(),
                  r["round_trips_per_step"].get<double>(), r["max_round_trips"].get<int>(),
                  r["rows_per_step"].get<double>());
    }
    if (m["rows"][0].contains("secure_remote_p50_ms")) {
      std::printf("  DDS Security (model server remote):\n  H  secure p50 / p99 ms   secure / plain p50  p99\n");
      for (const auto& r : m["rows"]) {
        std::printf("  %d  %8.2f / %8.2f     %5.2fx  %5.2fx\n", r["horizon"].get<int>(),
                    r["secure_remote_p50_ms"].get<double>(), r["secure_remote_p99_ms"].get<double>(),
                    r["secure_over_plain_p50"].get<double>(), r["secure_over_plain_p99"].get<double>());
      }
    }
  }
  std::printf("failures %d\n", failures);
  return failures == 0 ? 0 : 1;
}

const cli::Registrar kBenchControl{
    "bench-control", "control step time (argmin J and look-ahead) with the model in process and remote",
    [](CLI::App& app, const util::CommonOptions& common) -> cli::RunFn {
      auto o = std::make_shared<Options>();
      app.add_option("--model", o->models, "model file (repeat for several training sizes)")
          ->required()
          ->check(CLI::ExistingFile);
      app.add_option("--horizons", o->horizons, "look-ahead horizons H, the first 1 (e.g. 1,2,3)")
          ->delimiter(',')
          ->check(CLI::Range(1, 10))
          ->capture_default_str();
      app.add_option("--steps", o->steps, "control steps per side and horizon")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      app.add_flag("--json", o->json, "print JSON");
      return [o, &common] { return Run(*o, common); };
    }};

}  // namespace
