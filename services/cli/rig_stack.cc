#include "cli/rig_stack.h"

#include "cli/self_path.h"

#include <signal.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace rockex::cli {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

RigStack::RigStack(RigStackOptions options) : options_(std::move(options)) {
  if (options_.log_dir.empty()) options_.log_dir = (fs::temp_directory_path() / "rockex-logs").string();
  fs::create_directories(options_.log_dir);
}

RigStack::~RigStack() { Stop(); }

std::string RigStack::Bin(const std::string& service) const {
  return ServiceBinary(service, options_.bin_dir).string();
}

std::vector<std::string> RigStack::Common() const {
  std::vector<std::string> a{"--domain", std::to_string(options_.domain), "--rig", options_.rig, "--log-level",
                             options_.log_level};
  if (!options_.dds_config.empty()) {
    a.push_back("--dds-config");
    a.push_back(options_.dds_config);
  }
  return a;
}

namespace {

// `flag value` unless the caller's arguments already set `flag`.
void Default(std::vector<std::string>& argv, const std::string& flag, const std::string& value) {
  for (const auto& a : argv) {
    if (a == flag || a.rfind(flag + "=", 0) == 0) return;
  }
  argv.push_back(flag);
  argv.push_back(value);
}

}  // namespace

std::string RigStack::LogPath(const std::string& name) const {
  return (fs::path(options_.log_dir) / (name + ".log")).string();
}

std::string RigStack::Spawn(const std::string& name, std::vector<std::string> argv, const std::string& ready) {
  if (!fs::exists(argv.front())) throw std::runtime_error("cannot find " + argv.front() + " (use --bin-dir)");
  const auto common = Common();
  argv.insert(argv.begin() + 1, common.begin(), common.end());
  auto process = std::make_unique<util::Process>(argv, std::vector<std::string>{}, LogPath(name));
  // A service waits at most ~10 s for each of its peers before it says ready anyway.
  const auto line = process->WaitFor(ready, 60s);
  if (!line) {
    throw std::runtime_error(name + (process->Running() ? " did not say it is ready" : " exited at start") +
                             " (log: " + LogPath(name) + ")");
  }
  children_.push_back({name, std::move(argv), ready, std::move(process)});
  return *line;
}

void RigStack::Start() {
  // The recorder first, so it hears every service's first samples (and it is
  // stopped last, below).
  if (options_.recorder) {
    std::vector<std::string> rec{Bin("recorder"), "--out", options_.record_dir};
    rec.insert(rec.end(), options_.recorder_args.begin(), options_.recorder_args.end());
    Spawn("recorder", rec, "recording");
  }
  if (options_.spawn_model_server && !options_.model_path.empty()) {
    Spawn("model_server", {Bin("model_server"), "--model", options_.model_path, "--server-id",
                           options_.model_server_id.empty() ? "model-" + options_.rig : options_.model_server_id},
          "ready");
  }
  if (!options_.rig_services) return;
  // Simulator and bridge must agree on the mocap-to-world calibration, as a
  // real Motive and its bridge do (Motive is Y-up).
  const std::string calibration = (fs::path(options_.log_dir) / "calibration.txt").string();
  {
    std::ofstream f(calibration);
    f << "# mocap-to-world calibration shared by rig_sim and mocap_bridge\npreset = motive_y_up\n";
  }
  // The bridge picks a free UDP port and says which. A large receive buffer:
  // the simulator streams frames faster than real time, and a frame lost on
  // a loaded machine is one the estimator waits for (rig_sim repeats it).
  const std::string line =
      Spawn("mocap_bridge",
            {Bin("mocap_bridge"), "--port", "0", "--bind-address", "127.0.0.1", "--calibration", calibration,
             "--receive-buffer-bytes", "4194304"},
            "listening");
  std::istringstream ls(line);
  std::string word, port;
  ls >> word >> port;
  // A restarted bridge listens where rig_sim sends.
  auto& bridge_argv = children_.back().argv;
  for (std::size_t i = 0; i + 1 < bridge_argv.size(); ++i) {
    if (bridge_argv[i] == "--port") bridge_argv[i + 1] = port;
  }

  std::vector<std::string> sim{Bin("rig_sim"), "--natnet-dest", "127.0.0.1:" + port, "--calibration", calibration,
                               "--mocap-noise-m",
                               std::to_string(options_.mocap_noise_m), "--mocap-noise-rad",
                               std::to_string(options_.mocap_noise_rad)};
  if (options_.small_pit) sim.push_back("--small");
  if (!options_.cache_dir.empty()) {
    sim.push_back("--cache-dir");
    sim.push_back(options_.cache_dir);
  }
  sim.insert(sim.end(), options_.rig_sim_args.begin(), options_.rig_sim_args.end());
  Spawn("rig_sim", sim, "ready");

  // The wall-clock timeouts of a real rig, made long for a simulated one: a
  // lock-step simulator does not move while its peers stall, so a machine
  // busy with other work must not turn into a fault (each still fires, and
  // is counted, when a peer is really gone).
  std::vector<std::string> arm{Bin("arm_driver"), "--backend", "sim"};
  arm.insert(arm.end(), options_.arm_driver_args.begin(), options_.arm_driver_args.end());
  Default(arm, "--feedback-stale-periods", "1250");
  Spawn("arm_driver", arm, "ready");

  if (options_.estimator) {
    std::vector<std::string> est{Bin("estimator")};
    est.insert(est.end(), options_.estimator_args.begin(), options_.estimator_args.end());
    Default(est, "--predict-timeout-ms", "5000");
    Spawn("estimator", est, "ready");
  }
  if (options_.optimizer) {
    std::vector<std::string> opt{Bin("optimizer"), "--controller", options_.controller};
    opt.insert(opt.end(), options_.optimizer_args.begin(), options_.optimizer_args.end());
    Default(opt, "--predict-timeout-ms", "5000");
    Default(opt, "--max-bucket-silence-s", "10");
    Spawn("optimizer", opt, "ready");
  }
}

void RigStack::Restart(const std::string& name) {
  for (auto& c : children_) {
    if (c.name != name || name == "rig_sim") continue;
    if (c.process->Running()) {
      c.process->Signal(SIGKILL);
      c.process->Wait(2s);
    }
    c.process = std::make_unique<util::Process>(c.argv, std::vector<std::string>{}, LogPath(name));
    if (c.process->WaitFor(c.ready, 60s)) return;
    break;  // did not come back alone: restart everything
  }
  Stop();
  Start();
}

std::string RigStack::Dead() {
  for (auto& c : children_) {
    if (!c.process->Running()) return c.name;
  }
  return {};
}

void RigStack::Stop() {
  // Reverse order of start: controllers first, the simulator and model after
  // them, the recorder (started first) last, once the others are quiet.
  auto stop = [](Child& c) {
    c.process->Signal(SIGTERM);
    if (!c.process->Wait(5s)) {
      c.process->Signal(SIGKILL);
      c.process->Wait(2s);
    }
  };
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    if (it->name != "recorder") stop(*it);
  }
  for (auto& c : children_) {
    if (c.name != "recorder") continue;
    // The services' last samples may still be on their way to it, and no
    // one can acknowledge for a process that has exited: a short grace.
    std::this_thread::sleep_for(300ms);
    // It finishes its files on SIGTERM and prints its summary: read to its
    // end (a large recording takes a while to close), then wait.
    c.process->Signal(SIGTERM);
    RecorderEnd end;
    while (auto line = c.process->ReadLine(15s)) {
      if (line->rfind("summary", 0) == 0) end.summary = *line;
    }
    const auto rc = c.process->Wait(15s);
    if (!rc) {
      c.process->Signal(SIGKILL);
      c.process->Wait(2s);
    }
    end.exit_code = rc ? *rc : -1;
    recorder_end_ = end;
  }
  children_.clear();
}

}  // namespace rockex::cli
