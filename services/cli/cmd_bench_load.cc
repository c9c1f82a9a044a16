// rockex-cli-requires: rockex_dds rockex_model_client rockex_gp
// `rockex bench-load --model M.pb`: how many rigs one model server holds.
// Starts a rockex-model_server (--replicas K: K of them, rig i pinned to
// replica i % K; or uses --server-id of a running one) and
// ramps light-weight rig clients: one thread per rig with two
// RemotePredictors (its estimator's and its optimizer's, as a real rig has),
// each rig replaying at --rate-hz (1 Hz) one control step's request
// pattern: the estimator's 11-point batch without gradients (the UKF's sigma
// points), then the optimizer's batches, sequentially (each waits for the
// previous reply, as control::CaptureOptimizer does): 128 candidates without
// gradients, the 4 refine starts with gradients, then 3 refine rounds of 24
// points with gradients. Rigs start at random phases. At each
// level (--levels) it measures --seconds after --warmup-s and reports the
// p50/p99 Predict round trip over every call of that window (a timeout
// counts as --timeout-ms), calls/s, the servers' CPU (utime+stime from
// /proc/<pid>/stat over the window, summed, in % of one core) and this
// process's (the clients share the machine: both are reported), and the
// rest of the machine's busy CPU meanwhile (/proc/stat: other jobs).
// Baseline in the same run: the in-process cost of one rig step's
// predictions, and the rigs one fully busy core could serve at that cost.
// A level holds when p99 < --p99-ms and no call failed; the ramp stops after
// the first level that does not hold. The answer is the largest level held.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "util/percentile.h"
#include "cli/command.h"
#include "cli/self_path.h"
#include "gp/model_file.h"
#include "gp/rock_motion_model.h"
#include "model_client/remote_predictor.h"
#include "util/process.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string model;
  std::string server_id;  // non-empty: use this running server, start none
  std::vector<int> levels{10, 25, 50, 75, 100, 150, 200, 300};
  double seconds = 15;
  double warmup_s = 4;
  double rate_hz = 1.0;
  int timeout_ms = 2000;
  double p99_ms = 50;
  int estimator_points = 11;
  int optimizer_first_points = 128;
  int optimizer_points = 24;
  int optimizer_starts = 4;    // the second batch: the refine starts, with gradients
  int optimizer_requests = 5;  // screening, starts, then (n - 2) refine rounds
  std::string dispatch = "listener";
  int replicas = 1;  // model servers started; rig i uses replica i % replicas
  int workers = 0;   // the started servers' --workers (0: their default, one per core)
  bool json = false;
  bool keep_going = false;
};

using util::Percentile;

// utime + stime of a process, in seconds (0 when unreadable).
double CpuSeconds(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0;
  std::istringstream in(s.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && in >> field; ++i) {  // fields 3.. after "pid (comm)"
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// Busy CPU seconds of the whole machine (all cores) from /proc/stat.
double MachineBusySeconds() {
  std::ifstream f("/proc/stat");
  std::string cpu;
  double user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0, steal = 0;
  f >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal;
  return (user + nice + system + irq + softirq + steal) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

struct Sample {
  Clock::time_point start;
  double latency_ms;
  bool ok;
};

// One simulated rig: its estimator's and optimizer's model clients.
class Rig {
 public:
  Rig(const dds::Participant& p, const Options& o, const gp::LoadedModel& m, int index)
      : o_(o),
        estimator_(Client(p, o, index)),
        optimizer_(Client(p, o, index)),
        rng_(1000 + index) {
    Fill(m);
  }
  // A rig's model client, pinned to its replica (no failover: a bench of one server).
  static std::unique_ptr<model_client::RemotePredictor> Client(const dds::Participant& p, const Options& o, int index) {
    return std::make_unique<model_client::RemotePredictor>(
        p, model_client::RemotePredictorOptions{std::chrono::milliseconds(o.timeout_ms), ServerId(o, index), false});
  }
  // The inputs only (no model clients): for PredictLocally.
  Rig(const Options& o, const gp::LoadedModel& m, int index) : o_(o), rng_(1000 + index) { Fill(m); }
  // One step's requests, in process.
  void PredictLocally(const gp::RockMotionModel& model, gp::BatchPrediction& out) const {
    model.PredictBatch(x_est_, false, out);
    for (int k = 0; k < o_.optimizer_requests; ++k) model.PredictBatch(OptimizerBatch(k), k > 0, out);
  }

 private:
  void Fill(const gp::LoadedModel& m) {
    auto fill = [&](Eigen::MatrixXd& x, int n) {
      x.resize(n, gp::kInputDim);
      for (int i = 0; i < n; ++i) {
        for (int d = 0; d < gp::kInputDim; ++d) {
          std::uniform_real_distribution<double> u(m.input_min(d), m.input_max(d));
          x(i, d) = u(rng_);
        }
      }
    };
    fill(x_est_, o_.estimator_points);
    fill(x_opt_first_, o_.optimizer_first_points);
    fill(x_opt_starts_, o_.optimizer_starts);
    fill(x_opt_, o_.optimizer_points);
  }
  // The optimizer's k-th request of a step (k = 0: screening, no gradients).
  const Eigen::MatrixXd& OptimizerBatch(int k) const {
    return k == 0 ? x_opt_first_ : (k == 1 && o_.optimizer_starts > 0 ? x_opt_starts_ : x_opt_);
  }

 public:
  static std::string ServerId(const Options& o, int index) {
    return o.server_id.empty() ? "bench-load-" + std::to_string(index % o.replicas) : o.server_id;
  }
  bool WaitForServer() { return estimator_->WaitForServer(30s) && optimizer_->WaitForServer(30s); }

  void Start(const std::atomic<bool>& stop) {
    thread_ = std::thread([this, &stop] { Loop(stop); });
  }
  void Join() {
    if (thread_.joinable()) thread_.join();
  }
  // Samples that started in [a, b).
  void Collect(Clock::time_point a, Clock::time_point b, std::vector<double>& lat, int& failed, int& calls) {
    std::lock_guard lock(mutex_);
    for (const auto& s : samples_) {
      if (s.start < a || s.start >= b) continue;
      ++calls;
      if (!s.ok) ++failed;
      lat.push_back(s.ok ? s.latency_ms : static_cast<double>(o_.timeout_ms));
    }
    std::erase_if(samples_, [&](const Sample& s) { return s.start < b; });
  }

 private:
  void Call(model_client::RemotePredictor& r, const Eigen::MatrixXd& x, bool grad) {
    const auto a = Clock::now();
    const bool ok = r.Predict(x, grad, out_).ok;
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - a).count();
    std::lock_guard lock(mutex_);
    samples_.push_back({a, ms, ok});
  }
  void Loop(const std::atomic<bool>& stop) {
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / o_.rate_hz));
    std::uniform_real_distribution<double> phase(0.0, 1.0);
    auto next = Clock::now() + std::chrono::duration_cast<Clock::duration>(period * phase(rng_));
    while (!stop.load()) {
      std::this_thread::sleep_until(next);
      if (stop.load()) break;
      next += period;
      Call(*estimator_, x_est_, false);
      for (int k = 0; k < o_.optimizer_requests; ++k) Call(*optimizer_, OptimizerBatch(k), k > 0);
      if (Clock::now() > next) next = Clock::now();  // overrun: no burst to catch up
    }
  }

  const Options& o_;
  std::unique_ptr<model_client::RemotePredictor> estimator_, optimizer_;
  std::mt19937 rng_;
  Eigen::MatrixXd x_est_, x_opt_first_, x_opt_starts_, x_opt_;
  gp::BatchPrediction out_;
  std::thread thread_;
  std::mutex mutex_;
  std::vector<Sample> samples_;
};

int Run(const Options& o, const util::CommonOptions& common) {
  const gp::LoadedModel loaded = gp::LoadModelFile(o.model);
  const long long n_train = static_cast<long long>(loaded.model->training_size());
  // Baseline in the same run: one rig step's predictions in process (no DDS),
  // and what one fully busy core could serve at that cost.
  double step_ms = 0;
  {
    Rig probe_inputs_only(o, loaded, 0);
    std::vector<double> v;
    gp::BatchPrediction out;
    for (int i = 0; i < 15; ++i) {
      const auto a = Clock::now();
      probe_inputs_only.PredictLocally(*loaded.model, out);
      v.push_back(std::chrono::duration<double, std::milli>(Clock::now() - a).count());
    }
    step_ms = Percentile(v, 0.5);
  }
  // Rigs one fully busy core serves at that cost.
  const double one_core_rigs = step_ms > 0 ? 1000.0 / step_ms * o.rate_hz : 0.0;
  std::vector<std::unique_ptr<util::Process>> servers;
  if (o.server_id.empty()) {
    const std::string server_bin =
        cli::ServiceBinary("model_server").string();
    for (int k = 0; k < o.replicas; ++k) {
      std::vector<std::string> argv{server_bin, "--model", o.model, "--server-id", "bench-load-" + std::to_string(k),
                                    "--domain", std::to_string(common.domain), "--log-level", "warn", "--dispatch",
                                    o.dispatch};
      if (o.workers > 0) {
        argv.push_back("--workers");
        argv.push_back(std::to_string(o.workers));
      }
      servers.push_back(std::make_unique<util::Process>(argv));
    }
  }
  auto server_cpu_s = [&] {
    double sum = 0;
    for (auto& s : servers) sum += CpuSeconds(s->pid());
    return sum;
  };
  const bool measure_server = !servers.empty();
  dds::Participant p(common.domain, common.dds_config);
  std::atomic<bool> stop{false};
  std::vector<std::unique_ptr<Rig>> rigs;
  nlohmann::json table = nlohmann::json::array();
  int held = 0;
  const int ncpu = static_cast<int>(std::thread::hardware_concurrency());
  if (!o.json) {
    const std::string workers = o.workers > 0 ? std::to_string(o.workers) : "default";
    std::printf("bench-load: N=%lld, %d cores, %d model server(s) with %s worker(s), each rig at %.2f Hz: %d pts "
                "(estimator) + %d pts, then %d starts and %d x %d pts with gradients (optimizer); p99 bound %.0f ms, "
                "%.0f s per level\n",
                n_train, ncpu, o.server_id.empty() ? o.replicas : 1, workers.c_str(), o.rate_hz, o.estimator_points,
                o.optimizer_first_points, o.optimizer_starts, std::max(0, o.optimizer_requests - 2),
                o.optimizer_points, o.p99_ms, o.seconds);
    std::printf("in process, one rig step's predictions take %.2f ms (p50): one fully busy core per replica "
                "could serve at most %.0f rigs\n",
                step_ms, one_core_rigs);
    std::printf("%6s %9s %9s %9s %9s %7s %11s %11s %10s\n", "rigs", "calls/s", "p50 ms", "p99 ms", "max ms", "failed",
                "server %cpu", "client %cpu", "other %cpu");
  }
  int exit_code = 0;
  for (int level : o.levels) {
    while (static_cast<int>(rigs.size()) < level) {
      rigs.push_back(std::make_unique<Rig>(p, o, loaded, static_cast<int>(rigs.size())));
      if (!rigs.back()->WaitForServer()) {
        std::fprintf(stderr, "rockex bench-load: error: model server not matched\n");
        stop = true;
        for (auto& r : rigs) r->Join();
        return 1;
      }
      rigs.back()->Start(stop);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(o.warmup_s));
    const auto a = Clock::now();
    const double s0 = server_cpu_s(), c0 = CpuSeconds(getpid()), m0 = MachineBusySeconds();
    std::this_thread::sleep_for(std::chrono::duration<double>(o.seconds));
    const auto b = Clock::now();
    const double s1 = server_cpu_s(), c1 = CpuSeconds(getpid()), m1 = MachineBusySeconds();
    const double wall = std::chrono::duration<double>(b - a).count();
    std::vector<double> lat;
    int failed = 0, calls = 0;
    for (auto& r : rigs) r->Collect(a, b, lat, failed, calls);
    const double p50 = Percentile(lat, 0.5), p99 = Percentile(lat, 0.99),
                 mx = lat.empty() ? 0 : *std::max_element(lat.begin(), lat.end());
    const double server_cpu = measure_server ? 100.0 * (s1 - s0) / wall : -1, client_cpu = 100.0 * (c1 - c0) / wall;
    // Everything else on the machine meanwhile (other jobs share these cores).
    const double other_cpu = 100.0 * ((m1 - m0) - (c1 - c0) - (measure_server ? s1 - s0 : 0.0)) / wall;
    const bool ok = failed == 0 && p99 < o.p99_ms && calls > 0;
    if (ok) held = level;
    table.push_back({{"rigs", level}, {"calls_per_s", calls / wall}, {"p50_ms", p50}, {"p99_ms", p99},
                     {"max_ms", mx}, {"failed", failed}, {"server_cpu_pct", server_cpu},
                     {"client_cpu_pct", client_cpu}, {"other_cpu_pct", other_cpu}, {"held", ok}});
    if (!o.json) {
      std::printf("%6d %9.1f %9.2f %9.2f %9.2f %7d %11.0f %11.0f %10.0f%s\n", level, calls / wall, p50, p99, mx,
                  failed, server_cpu, client_cpu, other_cpu, ok ? "" : "   <- p99 bound exceeded or failures");
      std::fflush(stdout);
    }
    if (!ok && !o.keep_going) break;
  }
  stop = true;
  for (auto& r : rigs) r->Join();
  rigs.clear();
  for (auto& s : servers) s->Signal(SIGTERM);
  for (auto& s : servers) {
    if (!s->Wait(10s)) {
      s->Signal(SIGKILL);
      s->Wait(5s);
    }
  }
  if (o.json) {
    std::printf("%s\n", nlohmann::json{{"training_size", n_train}, {"cores", ncpu}, {"replicas", o.replicas}, {"workers", o.workers}, {"p99_bound_ms", o.p99_ms},
                                       {"rigs_held", held}, {"step_in_process_ms", step_ms},
                                       {"one_core_capacity_rigs", one_core_rigs},
                                       {"levels", table}}
                            .dump()
                            .c_str());
  } else {
    std::printf("largest number of rigs held (p99 < %.0f ms, no failure): %d at N=%lld (%.2f of %d replica(s) x the "
                "one-core capacity)\n",
                o.p99_ms, held, n_train, one_core_rigs > 0 ? held / (o.replicas * one_core_rigs) : 0.0,
                o.replicas);
  }
  return exit_code;
}

const cli::Registrar kBenchLoad{
    "bench-load", "rigs one model server holds: ramp 1 Hz estimator+optimizer request patterns, p99 and server CPU",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<Options>();
      app.add_option("--model", o->model, "model file (also gives the query range)")
          ->required()
          ->check(CLI::ExistingFile);
      app.add_option("--server-id", o->server_id, "use this running model server instead of starting one "
                                                  "(server CPU then not measured)");
      app.add_option("--levels", o->levels, "numbers of rigs to ramp through")->delimiter(',')->capture_default_str();
      app.add_option("--seconds", o->seconds, "measured seconds per level")->capture_default_str();
      app.add_option("--warmup-s", o->warmup_s, "seconds before measuring, after adding rigs")->capture_default_str();
      app.add_option("--rate-hz", o->rate_hz, "control steps per second per rig")
          ->check(util::Positive())
          ->capture_default_str();
      app.add_option("--timeout-ms", o->timeout_ms, "per round trip (a timeout is a failure)")->capture_default_str();
      app.add_option("--p99-ms", o->p99_ms, "a level holds when p99 is below this")->capture_default_str();
      app.add_option("--estimator-points", o->estimator_points, "estimator batch")->capture_default_str();
      app.add_option("--optimizer-first-points", o->optimizer_first_points, "optimizer's first batch")
          ->capture_default_str();
      app.add_option("--optimizer-starts", o->optimizer_starts,
                     "optimizer's second batch: its refine starts, with gradients (0: a refine batch instead)")
          ->check(CLI::Range(0, 4096))
          ->capture_default_str();
      app.add_option("--optimizer-points", o->optimizer_points, "optimizer's refine batches")->capture_default_str();
      app.add_option("--optimizer-requests", o->optimizer_requests,
                     "optimizer requests per step (screening, starts, then refine rounds)")
          ->capture_default_str();
      app.add_option("--dispatch", o->dispatch, "the started server's --dispatch")
          ->check(CLI::IsMember({"listener", "thread"}))
          ->capture_default_str();
      app.add_option("--replicas", o->replicas, "model servers to start; rig i uses replica i % replicas "
                                                "(server CPU is their sum)")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_option("--workers", o->workers, "the started servers' --workers (0: their default, one per core)")
          ->check(CLI::Range(0, 256))
          ->capture_default_str();
      app.add_flag("--keep-going", o->keep_going, "measure every level even after one fails");
      app.add_flag("--json", o->json, "print JSON");
      return [o, &common] { return Run(*o, common); };
    }};
}  // namespace
