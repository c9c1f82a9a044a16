// Service-level step times, local GP vs through rockex-model_server (spawned
// here on a private domain), at N = 500 and 1000 training points:
//  - estimator step: one completed command -> one RockEstimate (GP-UKF
//    predict of 11 sigma points in one batch + update), EstimatorCore;
//  - control step: RockEstimate in -> BucketCommand out (the ENGAGE
//    optimisation, <= 5 batched Predict calls), OptimizerCore; p50/p99 as
//    counters.
// Run: build/bench/estimator_bench (needs build/bin/rockex-model_server).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>

#include "control/model_engage.h"
#include "estimator/estimator_core.h"
#include "gp/model_file.h"
#include "integration/control/synthetic_model.h"
#include "model_client/remote_predictor.h"
#include "optimizer/optimizer_core.h"
#include "process.h"

namespace {
using namespace rockex;
using Clock = std::chrono::steady_clock;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared

// One model file and one server per N, kept for the whole run.
struct Served {
  std::unique_ptr<gp::RockMotionModel> local;
  std::unique_ptr<util::Process> server;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<model_client::RemotePredictor> remote;
};

Served& ServedModel(int n) {
  static std::map<int, Served> served;
  auto it = served.find(n);
  if (it != served.end()) return it->second;
  Served& s = served[n];
  s.local = test::StillRockModel(n);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("rockex_bench_" + std::to_string(getpid()) + "_" + std::to_string(n) + ".pb"))
                               .string();
  gp::SaveModelFile(path, *s.local, {});
  s.server = std::make_unique<util::Process>(
      std::vector<std::string>{test::BinPath("rockex-model_server"), "--model", path, "--server-id",
                               "bench" + std::to_string(n), "--domain", std::to_string(Domain()), "--log-level",
                               "warn"},
      std::vector<std::string>{}, "/dev/null");
  s.participant = std::make_unique<dds::Participant>(Domain());
  model_client::RemotePredictorOptions o;
  o.server = "bench" + std::to_string(n);
  o.timeout = std::chrono::milliseconds(5000);
  s.remote = std::make_unique<model_client::RemotePredictor>(*s.participant, o);
  if (!s.remote->WaitForServer(std::chrono::seconds(30))) throw std::runtime_error("model server did not come up");
  gp::BatchPrediction warm;
  s.remote->Predict(Eigen::MatrixXd::Constant(1, 8, 0.01), false, warm);
  return s;
}

gp::BatchPredictor& Model(int n, bool remote) {
  Served& s = ServedModel(n);
  return remote ? static_cast<gp::BatchPredictor&>(*s.remote) : static_cast<gp::BatchPredictor&>(*s.local);
}

void Percentiles(benchmark::State& state, std::vector<double>& us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["p50_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
}

void BM_EstimatorStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool remote = state.range(1) != 0;
  estimator::EstimatorConfig config;  // on the synthetic model's training ranges
  const Eigen::VectorXd lo = ServedModel(n).local->input_min(), hi = ServedModel(n).local->input_max();
  std::string error;
  config.model_domain = estimator::ModelDomainOf({lo.data(), 8}, {hi.data(), 8}, error);
  if (!config.model_domain) {
    state.SkipWithError(error.c_str());
    return;
  }
  estimator::EstimatorCore core(Model(n, remote), config);
  using rig::CommandKind;
  int64_t t = 0;
  uint64_t id = 1;
  double bx = 0.0;
  const double rx = 0.12;
  auto step = [&](rig::CommandKind kind, double dx) {
    rig::BucketCommand c;
    c.command_id = id++;
    c.kind = kind;
    c.dx_m = dx;
    c.duration_s = 1;
    core.OnCommand(c, 0);
    bx += kind == rig::CommandKind::kRelative ? dx : 0.0;
    t += 1'000'000'000;
    rig::BucketState b;
    b.stamp_ns = t;
    b.x_m = bx;
    b.last_completed_command_id = c.command_id;
    core.OnBucketState(b, 0);
    rig::RockPose p;
    p.stamp_ns = t;
    p.x_m = rx;
    core.OnRockPose(p, 0);
    return core.TakeEstimates();
  };
  rig::BucketState b0;
  core.OnBucketState(b0, 0);
  step(rig::CommandKind::kStop, 0);  // initialise
  std::vector<double> us;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    // Alternate forward/back so the state stays in the training box.
    auto e = step(rig::CommandKind::kRelative, (id % 2) ? 0.01 : -0.01);
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    if (e.size() != 1 || e[0].stale) state.SkipWithError("estimator step failed");
  }
  Percentiles(state, us);
}

void BM_ControlStep(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool remote = state.range(1) != 0;
  control::CaptureOptimizer opt(Model(n, remote), {});
  control::StageMachineConfig sc;
  sc.max_steps = 1 << 30;
  optimizer::OptimizerCore core(control::MakeModelController(opt, sc), {});
  int64_t t = 1'000'000'000;
  double bx = 0.0;
  rig::BucketState b;
  b.stamp_ns = t;
  core.StartEpisode(1, 0);
  core.OnBucketState(b, 0);
  std::vector<double> us;
  uint64_t in_flight = core.TakeCommands().at(0).command_id;
  auto complete_and_estimate = [&](uint64_t id) {
    t += 1'000'000'000;
    b.stamp_ns = t;
    b.x_m = bx;
    b.last_completed_command_id = id;
    core.OnBucketState(b, 0);
    rig::RockEstimate e;
    e.command_id = id;
    e.stamp_ns = t;
    e.mean << 0.08, 0.0, 0.0, 0.0, 0.15;  // always 8 cm behind: ENGAGE forever
    e.updated = true;
    const auto t0 = Clock::now();
    core.OnEstimate(e, 0);
    auto cs = core.TakeCommands();
    const double dt = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    core.TakeReports();
    return std::make_pair(cs, dt);
  };
  // Sync and approach steps first.
  while (core.stage() != control::Stage::kEngage) {
    auto [cs, dt] = complete_and_estimate(in_flight);
    if (cs.empty()) throw std::runtime_error("controller stopped before ENGAGE");
    in_flight = cs[0].command_id;
  }
  for (auto _ : state) {
    auto [cs, dt] = complete_and_estimate(in_flight);
    if (cs.empty() || cs[0].kind != rig::CommandKind::kRelative) {
      state.SkipWithError("no ENGAGE move");
      break;
    }
    in_flight = cs[0].command_id;
    us.push_back(dt);
  }
  Percentiles(state, us);
}

BENCHMARK(BM_EstimatorStep)->ArgNames({"N", "remote"})->ArgsProduct({{500, 1000}, {0, 1}})->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ControlStep)->ArgNames({"N", "remote"})->ArgsProduct({{500, 1000}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
