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
//
// With `--bridge-clients N --bridge-client-js tests/js/foxglove_client.mjs`
// it measures instead what the live view costs the controller: a simulated
// rig (rig_sim, arm_driver, mocap_bridge; small pit) streams with its
// bucket moving back and forth, and the in-process step runs over the same
// states three times: without the bridge, with rockex-foxglove_bridge and N
// decoding Foxglove clients (node) attached to that rig, and without again;
// it prints p50 / p99 of both ways and their ratios, and the load average.
// `--rig-cpus 0 --client-cpus 1` pins the benchmark, the rig and the bridge
// (which inherit it) to the first set and the clients to the second: the
// viewers' machines are not the rig host, and on one host the node clients'
// decoding would otherwise be charged to the bridge.
#include <sched.h>
#include <signal.h>
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>

#include "util/percentile.h"
#include "cli/command.h"
#include "cli/rig_session.h"
#include "cli/rig_stack.h"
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
  int bridge_clients = 0;        // > 0: the live-view overhead instead (see above)
  std::string bridge_client_js;  // tests/js/foxglove_client.mjs
  std::string node = "/usr/bin/node";
  std::vector<int> rig_cpus;     // --bridge-clients: the benchmark, rig and bridge on these CPUs (empty: any)
  std::vector<int> client_cpus;  // ... and the clients on these (empty: any)
  // Not the working directory (a benchmark run from the source tree would
  // litter it): the system temp directory unless given.
  std::string log_dir = (std::filesystem::temp_directory_path() / "rockex-bench-control").string();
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

// The model's training range (the ENGAGE region) and `steps` states drawn
// uniformly over it, the same for every side of a comparison (seed 7).
struct BenchStates {
  control::StateDomain domain;
  std::vector<ukf::RockState> states;
};
BenchStates DrawStates(const gp::LoadedModel& loaded, int steps) {
  BenchStates b;
  for (int d = 0; d < ukf::kStateDim; ++d) {
    b.domain.min(d) = loaded.input_min(d);
    b.domain.max(d) = loaded.input_max(d);
  }
  std::mt19937 rng(7);
  b.states.resize(static_cast<std::size_t>(steps));
  for (auto& x : b.states) {
    for (int d = 0; d < ukf::kStateDim; ++d) {
      std::uniform_real_distribution<double> u(b.domain.min(d), b.domain.max(d));
      x(d) = u(rng);
    }
  }
  return b;
}

// The figures of one model file, or nullopt when its server did not come up.
std::optional<nlohmann::json> BenchModel(const std::string& model, const Options& o, const util::CommonOptions& common,
                                         int& failures) {
  const gp::LoadedModel loaded = gp::LoadModelFile(model);
  const BenchStates drawn = DrawStates(loaded, o.steps);
  const control::StateDomain& domain = drawn.domain;
  const std::vector<ukf::RockState>& states = drawn.states;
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

// ---- --bridge-clients: the live view's cost to the control step --------

// A simulated rig whose bucket moves back and forth (+-2 cm in 1 s
// commands) without pause, so that every rig topic streams at servo rate.
class StreamingRig {
 public:
  StreamingRig(const util::CommonOptions& common, const std::string& log_dir) {
    cli::RigStackOptions ro;
    ro.domain = common.domain;
    ro.rig = common.rig;
    ro.log_dir = log_dir;
    ro.log_level = "warn";
    ro.dds_config = common.dds_config;
    ro.spawn_model_server = false;
    ro.estimator = false;
    ro.optimizer = false;
    ro.small_pit = true;
    stack_ = std::make_unique<cli::RigStack>(ro);
    stack_->Start();
    participant_ = std::make_unique<dds::Participant>(common.domain, common.dds_config);
    session_ = std::make_unique<cli::RigSession>(*participant_, common.rig, cli::RigSessionOptions{"bench-control"});
    if (!session_->WaitForCommandReaders(1, 30s) || !session_->WaitForResetServer(30s) || !session_->WaitForState(30s)) {
      throw std::runtime_error("the simulated rig did not come up; see " + log_dir);
    }
    cli::ResetSpec spec;
    spec.episode = 1;
    spec.rock_id = "train_small";
    spec.seed = 7;
    const auto r = session_->Reset(spec, 120s);
    if (!r.ok()) throw std::runtime_error(std::string("rig reset failed: ") + r.error);
    mover_ = std::thread([this] {
      for (int k = 0; !stop_; ++k) {
        session_->Poll(0ms);
        const uint64_t id = session_->Send(rockex_COMMAND_RELATIVE, k % 2 == 0 ? 0.02 : -0.02, 0.0, 0.0, 1.0);
        if (session_->Await(id, 30s) != cli::CommandResult::kCompleted) ++failed_;
        ++commands_;
      }
    });
  }
  ~StreamingRig() {
    stop_ = true;
    if (mover_.joinable()) mover_.join();
    session_.reset();
    participant_.reset();
    stack_->Stop();
  }
  long commands() const { return commands_; }
  long failed() const { return failed_; }

 private:
  std::unique_ptr<cli::RigStack> stack_;
  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<cli::RigSession> session_;
  std::thread mover_;
  std::atomic<bool> stop_{false};
  std::atomic<long> commands_{0}, failed_{0};
};

std::array<double, 3> LoadAverage() {
  std::array<double, 3> l{NAN, NAN, NAN};
  getloadavg(l.data(), 3);
  return l;
}

std::string CpuList(const std::vector<int>& cpus) {
  std::string s;
  for (int c : cpus) s += (s.empty() ? "" : ",") + std::to_string(c);
  return s;
}

// Pins this process (and so every child it starts from now on) to `cpus`.
void PinSelf(const std::vector<int>& cpus) {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (int c : cpus) CPU_SET(c, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0) {
    throw std::runtime_error("cannot pin to CPUs " + CpuList(cpus) + ": " + std::strerror(errno));
  }
}

std::optional<nlohmann::json> BenchBridge(const std::string& model, const Options& o,
                                          const util::CommonOptions& common, int& failures) {
  const gp::LoadedModel loaded = gp::LoadModelFile(model);
  const BenchStates drawn = DrawStates(loaded, o.steps);
  const control::StateDomain& domain = drawn.domain;
  const std::vector<ukf::RockState>& states = drawn.states;
  std::filesystem::create_directories(o.log_dir);
  if (!o.rig_cpus.empty()) PinSelf(o.rig_cpus);  // before the rig and the bridge start: they inherit it
  StreamingRig rig(common, o.log_dir);
  Planners planners(*loaded.model, domain, o.horizons);
  std::vector<Side> warm, before, with, after;
  Measure(planners, {states.begin(), states.begin() + std::min<int>(5, o.steps)}, warm);
  const auto load0 = LoadAverage();
  Measure(planners, states, before);

  nlohmann::json client_summary;
  {
    util::Process bridge({cli::ServiceBinary("foxglove_bridge").string(), "--domain", std::to_string(common.domain),
                          "--rig", common.rig, "--port", "0", "--log-level", "warn"},
                         {}, o.log_dir + "/foxglove_bridge.log");
    const auto listening = bridge.WaitFor("listening", 20s);
    if (!listening || !bridge.WaitFor("ready", 20s)) {
      std::fprintf(stderr, "rockex bench-control: error: the bridge did not start; see %s/foxglove_bridge.log\n",
                   o.log_dir.c_str());
      return std::nullopt;
    }
    const std::string port = listening->substr(listening->rfind(':') + 1);
    std::vector<std::string> argv{o.node, o.bridge_client_js, "--url", "ws://127.0.0.1:" + port, "--rig", common.rig,
                                  "--duration-s", "0", "--clients", std::to_string(o.bridge_clients)};
    if (!o.client_cpus.empty()) argv.insert(argv.begin(), {"/usr/bin/taskset", "-c", CpuList(o.client_cpus)});
    util::Process clients(argv, {}, o.log_dir + "/foxglove_clients.log");
    std::this_thread::sleep_for(3s);  // connected and subscribed (a benchmark, not a test: no handshake to wait on)
    Measure(planners, states, with);
    clients.Signal(SIGINT);
    const auto lines = clients.ReadAll(60s);
    clients.Wait(10s);
    if (!lines.empty()) client_summary = nlohmann::json::parse(lines.back(), nullptr, false);
    bridge.Signal(SIGINT);
    bridge.ReadAll(20s);
    bridge.Wait(10s);
  }
  Measure(planners, states, after);
  const auto load1 = LoadAverage();

  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t h = 0; h < o.horizons.size(); ++h) {
    std::vector<double> without = before[h].ms;
    without.insert(without.end(), after[h].ms.begin(), after[h].ms.end());
    failures += before[h].failures + with[h].failures + after[h].failures;
    const double p50 = Percentile(without, 0.5), p99 = Percentile(without, 0.99);
    const double bp50 = Percentile(with[h].ms, 0.5), bp99 = Percentile(with[h].ms, 0.99);
    rows.push_back({{"horizon", o.horizons[h]},
                    {"no_bridge_p50_ms", p50},
                    {"no_bridge_p99_ms", p99},
                    {"before_p99_ms", Percentile(before[h].ms, 0.99)},
                    {"after_p99_ms", Percentile(after[h].ms, 0.99)},
                    {"bridge_p50_ms", bp50},
                    {"bridge_p99_ms", bp99},
                    {"bridge_over_no_bridge_p50", bp50 / std::max(1e-9, p50)},
                    {"bridge_over_no_bridge_p99", bp99 / std::max(1e-9, p99)}});
  }
  long received = 0;
  bool clients_ok = false;
  if (client_summary.is_object() && client_summary.contains("clients")) {
    for (const auto& c : client_summary["clients"]) received += c.value("messages", 0L);
    clients_ok = client_summary.value("ok", false);
  }
  if (rig.failed() > 0 || !clients_ok) ++failures;
  return nlohmann::json{{"model", model},
                        {"training_size", loaded.model->training_size()},
                        {"clients", o.bridge_clients},
                        {"rig_cpus", o.rig_cpus.empty() ? "any" : CpuList(o.rig_cpus)},
                        {"client_cpus", o.client_cpus.empty() ? "any" : CpuList(o.client_cpus)},
                        {"client_messages", received},
                        {"clients_ok", clients_ok},
                        {"rig_commands", rig.commands()},
                        {"rig_commands_failed", rig.failed()},
                        {"load_average_start", load0},
                        {"load_average_end", load1},
                        {"rows", rows}};
}

// Runs `bench` on every --model into `all`; the exit code when done here
// (a model's side did not come up, or --json printed everything), else
// nullopt and the caller prints the text table.
using BenchFn = std::optional<nlohmann::json> (*)(const std::string&, const Options&, const util::CommonOptions&, int&);
std::optional<int> BenchEachModel(const Options& o, const util::CommonOptions& common, BenchFn bench,
                                  nlohmann::json& all, int& failures) {
  all = nlohmann::json::array();
  for (const std::string& m : o.models) {
    const auto j = bench(m, o, common, failures);
    if (!j) return 1;
    all.push_back(*j);
  }
  if (!o.json) return std::nullopt;
  std::printf("%s\n", nlohmann::json{{"steps", o.steps}, {"models", all}, {"failures", failures}}.dump().c_str());
  return failures == 0 ? 0 : 1;
}

int RunBridge(const Options& o, const util::CommonOptions& common) {
  if (o.bridge_client_js.empty()) {
    std::fprintf(stderr, "rockex bench-control: error: --bridge-clients needs --bridge-client-js\n");
    return util::kUsageError;
  }
  int failures = 0;
  nlohmann::json all;
  if (const auto rc = BenchEachModel(o, common, BenchBridge, all, failures)) return *rc;
  std::printf("control step in process (estimate -> command) while a simulated rig streams, %d states per side:\n"
              "without the Foxglove bridge (before and after) and with it and N clients attached\n", o.steps);
  for (const auto& m : all) {
    const auto& l0 = m["load_average_start"];
    const auto& l1 = m["load_average_end"];
    std::printf("CPUs: benchmark, rig and bridge %s; clients %s\n", m["rig_cpus"].get<std::string>().c_str(),
                m["client_cpus"].get<std::string>().c_str());
    std::printf("N=%lld (%s), %d clients (%ld messages received, %s), %ld rig commands (%ld failed)\n"
                "load average %.2f %.2f %.2f at the start, %.2f %.2f %.2f at the end\n",
                m["training_size"].get<long long>(), m["model"].get<std::string>().c_str(), m["clients"].get<int>(),
                m["client_messages"].get<long>(), m["clients_ok"].get<bool>() ? "checks ok" : "CHECKS FAILED",
                m["rig_commands"].get<long>(), m["rig_commands_failed"].get<long>(), l0[0].get<double>(),
                l0[1].get<double>(), l0[2].get<double>(), l1[0].get<double>(), l1[1].get<double>(), l1[2].get<double>());
    std::printf("  H  no bridge p50 / p99 ms (p99 before, after)   bridge p50 / p99 ms   bridge / none p50  p99\n");
    for (const auto& r : m["rows"]) {
      std::printf("  %d  %8.2f / %8.2f  (%8.2f, %8.2f)       %8.2f / %8.2f     %5.2fx  %5.2fx\n",
                  r["horizon"].get<int>(), r["no_bridge_p50_ms"].get<double>(), r["no_bridge_p99_ms"].get<double>(),
                  r["before_p99_ms"].get<double>(), r["after_p99_ms"].get<double>(), r["bridge_p50_ms"].get<double>(),
                  r["bridge_p99_ms"].get<double>(), r["bridge_over_no_bridge_p50"].get<double>(),
                  r["bridge_over_no_bridge_p99"].get<double>());
    }
  }
  std::printf("failures %d\n", failures);
  return failures == 0 ? 0 : 1;
}

int Run(const Options& o, const util::CommonOptions& common) {
  if (o.horizons.empty() || o.horizons[0] != 1) {
    std::fprintf(stderr, "rockex bench-control: error: --horizons must start with 1 (the ratios are to H = 1)\n");
    return util::kUsageError;
  }
  if (o.bridge_clients > 0) return RunBridge(o, common);
  int failures = 0;
  nlohmann::json all;
  if (const auto rc = BenchEachModel(o, common, BenchModel, all, failures)) return *rc;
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
      app.add_option("--bridge-clients", o->bridge_clients,
                     "measure the live view's cost instead: the step without and with rockex-foxglove_bridge and "
                     "this many Foxglove clients on a streaming simulated rig")
          ->check(CLI::Range(0, 200));
      app.add_option("--bridge-client-js", o->bridge_client_js, "the Foxglove clients (tests/js/foxglove_client.mjs)")
          ->check(CLI::ExistingFile);
      app.add_option("--node", o->node, "node, for the clients")->capture_default_str();
      app.add_option("--rig-cpus", o->rig_cpus,
                     "--bridge-clients: pin the benchmark, the rig and the bridge to these CPUs (e.g. 0)")
          ->delimiter(',')
          ->check(CLI::Range(0, 1023));
      app.add_option("--client-cpus", o->client_cpus,
                     "--bridge-clients: run the clients on these CPUs (e.g. 1: the viewers are not on the rig host)")
          ->delimiter(',')
          ->check(CLI::Range(0, 1023));
      app.add_option("--log-dir", o->log_dir, "logs of the rig, the bridge and the clients (--bridge-clients)")
          ->capture_default_str();
      return [o, &common] { return Run(*o, common); };
    }};

}  // namespace
