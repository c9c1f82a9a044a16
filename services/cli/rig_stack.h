// A whole simulated rig as child processes — rig_sim, arm_driver,
// mocap_bridge, estimator, optimizer, optionally recorder and model_server —
// each a real service binary talking over DDS, for campaigns, data
// collection and the demo. The destructor stops them all. It owns the
// rig's recorder too (also a recorder alone: rig_services false): started
// first, stopped last, its summary kept (recorder_end()).
//
// Start-up is a handshake, not a sleep: each service is started once the
// ones it reads from are up, and Start() returns when every one has said
// "ready" on stdout (util/ready.h: its streams matched, its model there),
// so the first trial never races a service that is still starting.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "util/process.h"

namespace rockex::cli {

struct RigStackOptions {
  std::string bin_dir;             // where rockex-<service> binaries are (default: next to rockex, cli/self_path.h)
  int domain = 0;
  std::string rig = "rig1";
  std::string log_dir;             // each service's stderr goes to <log_dir>/<service>.log
  std::string log_level = "info";
  std::string dds_config;
  // Model server: started here when model_path is set and spawn_model_server.
  bool spawn_model_server = true;
  std::string model_path;
  std::string model_server_id;     // default "model-<rig>"
  // false: no rig at all, only the model server (a compute node's stack,
  // shared by the rig stacks of a parallel campaign).
  bool rig_services = true;
  // Which services to run.
  bool estimator = true;
  bool optimizer = true;
  bool recorder = false;           // started first and stopped last, so it misses nothing
  std::string record_dir;
  std::vector<std::string> recorder_args;  // extra rockex-recorder flags
  std::string controller = "gp";   // optimizer --controller
  // Simulator.
  bool small_pit = false;
  std::string cache_dir;
  double mocap_noise_m = 0.0005;
  double mocap_noise_rad = 0.002;
  std::vector<std::string> rig_sim_args, estimator_args, optimizer_args, arm_driver_args;
};

class RigStack {
 public:
  explicit RigStack(RigStackOptions options);
  ~RigStack();
  // Starts every service and waits until each says it is up. Throws
  // std::runtime_error naming the service that failed (see its log).
  void Start();
  void Stop();
  // Empty when all are running, else the name of one that exited.
  std::string Dead();
  // Starts `name` again with the arguments it had (the mocap bridge on the
  // UDP port it had) and waits for its ready line. rig_sim cannot come back
  // alone (its clock would restart at 0 under services that hold later
  // stamps): for it, and when a restart fails, the whole stack is stopped
  // and started again. Throws std::runtime_error as Start() does.
  void Restart(const std::string& name);
  const RigStackOptions& options() const { return options_; }

  // How the recorder ended, once Stop() stopped it: its "summary ..." line
  // ("" when it printed none) and its exit code (-1: it did not exit).
  struct RecorderEnd {
    std::string summary;
    int exit_code = -1;
  };
  const std::optional<RecorderEnd>& recorder_end() const { return recorder_end_; }

 private:
  struct Child {
    std::string name;
    std::vector<std::string> argv;  // as spawned (common flags included)
    std::string ready;              // the stdout line that says it is up
    std::unique_ptr<util::Process> process;
  };
  std::string Bin(const std::string& service) const;
  std::vector<std::string> Common() const;
  // Spawns and waits for the line containing `ready`; returns that line.
  std::string Spawn(const std::string& name, std::vector<std::string> argv, const std::string& ready);
  std::string LogPath(const std::string& name) const;

  RigStackOptions options_;
  std::vector<Child> children_;
  std::optional<RecorderEnd> recorder_end_;
};

}  // namespace rockex::cli
