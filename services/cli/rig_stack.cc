#include "cli/rig_stack.h"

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
  if (options_.bin_dir.empty()) options_.bin_dir = fs::canonical("/proc/self/exe").parent_path().string();
  if (options_.log_dir.empty()) options_.log_dir = (fs::temp_directory_path() / "rockex-logs").string();
  fs::create_directories(options_.log_dir);
}

RigStack::~RigStack() { Stop(); }

std::string RigStack::Bin(const std::string& service) const {
  return (fs::path(options_.bin_dir) / ("rockex-" + service)).string();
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

util::Process& RigStack::Spawn(const std::string& name, std::vector<std::string> argv) {
  const auto common = Common();
  argv.insert(argv.begin() + 1, common.begin(), common.end());
  const std::string log = (fs::path(options_.log_dir) / (name + ".log")).string();
  children_.push_back({name, std::make_unique<util::Process>(argv, std::vector<std::string>{}, log)});
  return *children_.back().process;
}

void RigStack::Start() {
  auto fail = [&](const std::string& who, const std::string& why) {
    throw std::runtime_error(who + " " + why + " (log: " + (fs::path(options_.log_dir) / (who + ".log")).string() + ")");
  };
  // The recorder first, so it hears every service's first samples (and it is
  // stopped last, below).
  if (options_.recorder) {
    auto& rec = Spawn("recorder", {Bin("recorder"), "--out", options_.record_dir});
    if (!rec.WaitFor("recording", 20s)) fail("recorder", "did not start");
  }
  if (options_.spawn_model_server && !options_.model_path.empty()) {
    Spawn("model_server", {Bin("model_server"), "--model", options_.model_path, "--server-id",
                           "model-" + options_.rig});
  }
  // Simulator and bridge must agree on the mocap-to-world calibration, as a
  // real Motive and its bridge do (Motive is Y-up).
  const std::string calibration = (fs::path(options_.log_dir) / "calibration.txt").string();
  {
    std::ofstream f(calibration);
    f << "# mocap-to-world calibration shared by rig_sim and mocap_bridge\npreset = motive_y_up\n";
  }
  // The bridge picks a free UDP port and says which.
  auto& bridge = Spawn("mocap_bridge", {Bin("mocap_bridge"), "--port", "0", "--bind-address", "127.0.0.1",
                                        "--calibration", calibration});
  const auto line = bridge.WaitFor("listening", 20s);
  if (!line) fail("mocap_bridge", "did not start");
  std::istringstream ls(*line);
  std::string word, port;
  ls >> word >> port;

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
  Spawn("rig_sim", sim);

  std::vector<std::string> arm{Bin("arm_driver"), "--backend", "sim"};
  arm.insert(arm.end(), options_.arm_driver_args.begin(), options_.arm_driver_args.end());
  Spawn("arm_driver", arm);

  if (options_.estimator) {
    std::vector<std::string> est{Bin("estimator")};
    est.insert(est.end(), options_.estimator_args.begin(), options_.estimator_args.end());
    Spawn("estimator", est);
  }
  if (options_.optimizer) {
    std::vector<std::string> opt{Bin("optimizer"), "--controller", options_.controller};
    opt.insert(opt.end(), options_.optimizer_args.begin(), options_.optimizer_args.end());
    Spawn("optimizer", opt);
  }
  std::this_thread::sleep_for(300ms);
  const std::string dead = Dead();
  if (!dead.empty()) fail(dead, "exited at start");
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
    if (c.name == "recorder") {
      std::this_thread::sleep_for(300ms);  // let the last samples reach it
      stop(c);
    }
  }
  children_.clear();
}

}  // namespace rockex::cli
