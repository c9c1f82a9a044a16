// rockex-cli-requires: rockex_dds rockex_gp rockex_model_client
// `rockex bench predict --model M.pb`: model-server round trip for a batch
// (default 11 points: the UKF's sigma points) next to the same prediction
// in process, in the same run, as a ratio.
#include <signal.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <random>

#include <nlohmann/json.hpp>

#include "util/percentile.h"
#include "cli/command.h"
#include "cli/self_path.h"
#include "gp/model_file.h"
#include "model_client/remote_predictor.h"
#include "util/process.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

struct Options {
  std::string model;
  int points = 11;
  int calls = 300;
  bool gradient = false;
  bool json = false;
};

using util::Percentile;

int Run(const Options& o, const util::CommonOptions& common) {
  const gp::LoadedModel loaded = gp::LoadModelFile(o.model);
  // Query points spread over the training range.
  std::mt19937 rng(1);
  Eigen::MatrixXd x(o.points, gp::kInputDim);
  for (int i = 0; i < o.points; ++i) {
    for (int d = 0; d < gp::kInputDim; ++d) {
      std::uniform_real_distribution<double> u(loaded.input_min(d), loaded.input_max(d));
      x(i, d) = u(rng);
    }
  }
  std::vector<double> local_us, remote_us;
  gp::BatchPrediction out;
  for (int i = 0; i < o.calls; ++i) {
    const auto a = std::chrono::steady_clock::now();
    loaded.model->PredictBatch(x, o.gradient, out);
    local_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
  const std::string server_bin = cli::ServiceBinary("model_server").string();
  util::Process server({server_bin, "--model", o.model, "--server-id", "bench", "--domain",
                        std::to_string(common.domain), "--log-level", "warn"});
  dds::Participant p(common.domain, common.dds_config);
  model_client::RemotePredictor remote(p, {2000ms, "bench", false});
  if (!remote.WaitForServer(30s)) {
    std::fprintf(stderr, "rockex bench predict: error: model server did not come up\n");
    return 1;
  }
  for (int i = 0; i < 20; ++i) remote.Predict(x, o.gradient, out);
  int failures = 0;
  for (int i = 0; i < o.calls; ++i) {
    const auto a = std::chrono::steady_clock::now();
    if (!remote.Predict(x, o.gradient, out).ok) ++failures;
    remote_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
  server.Signal(SIGTERM);
  server.Wait(5s);
  const double lp50 = Percentile(local_us, 0.5), rp50 = Percentile(remote_us, 0.5), rp99 = Percentile(remote_us, 0.99);
  nlohmann::json j{{"training_size", loaded.model->training_size()}, {"points", o.points},
                   {"gradient", o.gradient},   {"local_p50_us", lp50},
                   {"remote_p50_us", rp50},    {"remote_p99_us", rp99},
                   {"remote_over_local", lp50 > 0 ? rp50 / lp50 : 0.0}, {"failures", failures}};
  if (o.json) {
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("predict %d points%s, N=%lld\n", o.points, o.gradient ? " with gradients" : "",
                static_cast<long long>(loaded.model->training_size()));
    std::printf("  in process      p50 %9.1f us\n", lp50);
    std::printf("  model server    p50 %9.1f us   p99 %9.1f us   (round trip, other process)\n", rp50, rp99);
    std::printf("  ratio remote/local p50: %.2f   failures: %d\n", lp50 > 0 ? rp50 / lp50 : 0.0, failures);
  }
  return failures == 0 ? 0 : 1;
}

const cli::Registrar kBenchPredict{"bench-predict", "model-server round trip vs in-process prediction",
                                   [](CLI::App& app, const util::CommonOptions& common) {
                                     auto o = std::make_shared<Options>();
                                     app.add_option("--model", o->model, "model file")->required()->check(CLI::ExistingFile);
                                     app.add_option("--points", o->points, "points per batch")->capture_default_str();
                                     app.add_option("--calls", o->calls, "calls per side")->capture_default_str();
                                     app.add_flag("--gradient", o->gradient, "ask for input gradients");
                                     app.add_flag("--json", o->json, "print JSON");
                                     return [o, &common] { return Run(*o, common); };
                                   }};
}  // namespace
