// rockex-cli-requires: rockex_dds rockex_gp rockex_model_client rockex_control
// `rockex bench-control --model M.pb`: the capture controller's step time —
// one CaptureOptimizer::Optimize (argmin J, eq. 20), estimate in, command
// out — with the model in process and through a model server in another
// process, in the same run, plus model round trips and rows per step. States
// are drawn over the model's training range (the ENGAGE region).
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>

#include "cli/bench_stats.h"
#include "cli/command.h"
#include "control/optimizer.h"
#include "gp/model_file.h"
#include "model_client/remote_predictor.h"
#include "util/process.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

struct Options {
  std::string model;
  int steps = 100;
  bool json = false;
};

using cli::Percentile;

struct Side {
  std::vector<double> ms;
  long round_trips = 0, rows = 0;
  int failures = 0;
};

Side Measure(gp::BatchPredictor& predictor, const std::vector<ukf::RockState>& states,
             const control::StateDomain& domain) {
  control::OptimizerConfig cfg;
  cfg.domain = domain;
  control::CaptureOptimizer opt(predictor, cfg);
  Side s;
  for (const auto& x : states) {
    const auto a = std::chrono::steady_clock::now();
    const control::OptimizeResult r = opt.Optimize(x);
    s.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count());
    s.round_trips += r.predict_calls;
    s.rows += r.evaluations;
    if (!r.ok) ++s.failures;
  }
  return s;
}

int Run(const Options& o, const util::CommonOptions& common) {
  const gp::LoadedModel loaded = gp::LoadModelFile(o.model);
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
  const Side local = Measure(*loaded.model, states, domain);

  const std::string server_bin =
      (std::filesystem::canonical("/proc/self/exe").parent_path() / "rockex-model_server").string();
  util::Process server({server_bin, "--model", o.model, "--server-id", "bench-control", "--domain",
                        std::to_string(common.domain), "--log-level", "warn"});
  dds::Participant p(common.domain, common.dds_config);
  model_client::RemotePredictor remote(p, {2000ms, "bench-control", false});
  if (!remote.WaitForServer(30s)) {
    std::fprintf(stderr, "rockex bench-control: error: model server did not come up\n");
    return 1;
  }
  Measure(remote, {states.begin(), states.begin() + std::min<int>(5, o.steps)}, domain);  // warm-up
  const Side far = Measure(remote, states, domain);
  server.Signal(SIGTERM);
  server.Wait(5s);

  const double n = static_cast<double>(o.steps);
  nlohmann::json j{{"training_size", loaded.model->training_size()},
                   {"steps", o.steps},
                   {"local_p50_ms", Percentile(local.ms, 0.5)},
                   {"local_p99_ms", Percentile(local.ms, 0.99)},
                   {"remote_p50_ms", Percentile(far.ms, 0.5)},
                   {"remote_p99_ms", Percentile(far.ms, 0.99)},
                   {"round_trips_per_step", far.round_trips / n},
                   {"rows_per_step", far.rows / n},
                   {"remote_over_local_p50", Percentile(far.ms, 0.5) / std::max(1e-9, Percentile(local.ms, 0.5))},
                   {"failures", local.failures + far.failures}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("control step (argmin J, estimate -> command), N=%lld, %d steps\n",
                static_cast<long long>(loaded.model->training_size()), o.steps);
    std::printf("  model in process   p50 %8.2f ms   p99 %8.2f ms\n", Percentile(local.ms, 0.5), Percentile(local.ms, 0.99));
    std::printf("  model server       p50 %8.2f ms   p99 %8.2f ms   (other process, DDS)\n", Percentile(far.ms, 0.5),
                Percentile(far.ms, 0.99));
    std::printf("  round trips/step %.2f (target <= 5), rows/step %.0f, remote/local p50 %.2f, failures %d\n",
                far.round_trips / n, far.rows / n, j["remote_over_local_p50"].get<double>(),
                local.failures + far.failures);
  }
  return local.failures + far.failures == 0 ? 0 : 1;
}

const cli::Registrar kBenchControl{
    "bench-control", "control step time (argmin J) with the model in process and remote",
    [](CLI::App& app, const util::CommonOptions& common) -> cli::RunFn {
      auto o = std::make_shared<Options>();
      app.add_option("--model", o->model, "model file")->required()->check(CLI::ExistingFile);
      app.add_option("--steps", o->steps, "control steps per side")->check(CLI::Range(1, 100000))->capture_default_str();
      app.add_flag("--json", o->json, "print JSON");
      return [o, &common] { return Run(*o, common); };
    }};

}  // namespace
