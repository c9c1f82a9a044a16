// A whole simulated rig as separate processes (rockex-rig_sim,
// rockex-arm_driver --backend sim, optionally rockex-mocap_bridge) on a
// private DDS domain, and the test's side of it: the SimReset rpc client,
// BucketCommand out, BucketState / GroundTruth / RockPose / EpisodeEvent in.
// Shared by the rig system test and the lock-step benchmark.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dds/endpoint.h"
#include "dds/rpc_client.h"
#include "dds/types.h"
#include "process.h"

namespace rockex::test {

struct RigProcessOptions {
  std::string rig;                      // rig id (partition rig/<rig>)
  std::vector<std::string> rig_sim_args;  // extra flags for rockex-rig_sim
  bool with_bridge = true;
  std::vector<std::string> bridge_args;
  std::string work_dir;                 // logs, calibration file
  std::string cache_dir;                // soil cache; empty: work_dir/soil-cache
};

class RigProcesses {
 public:
  // Starts bridge (port 0: ephemeral, read from its "listening" line), rig_sim
  // (NatNet to that port, same calibration file as the bridge) and arm_driver;
  // waits for rig_sim's "ready" line. Throws std::runtime_error when a
  // process does not come up.
  explicit RigProcesses(const RigProcessOptions& options);
  ~RigProcesses();
  Process& rig_sim() { return *rig_sim_; }
  Process& arm_driver() { return *arm_driver_; }
  const std::string& rig_sim_log() const { return rig_sim_log_; }
  // Sends SIGINT to all and waits (up to 10 s each); returns rig_sim's exit code.
  int Stop();

 private:
  std::unique_ptr<Process> bridge_, rig_sim_, arm_driver_;
  std::string rig_sim_log_;
};

// utime + stime of a process (s), from /proc/<pid>/stat; -1 if unreadable.
double ProcessCpuSeconds(int pid);

class RigClient {
 public:
  explicit RigClient(const std::string& rig);

  // Waits for the reset server, the driver's BucketState and our command's reader.
  bool Connect(std::chrono::milliseconds timeout);

  struct ResetResult {
    bool ok = false;
    std::string error;
    rockex_SimResetReply reply{};
    rockex_GroundTruth truth{};   // the GroundTruth published right after the reset
    rockex_BucketState idle{};    // the driver, idle at the new bucket pose
  };
  // Resets through the rpc, then waits for the reset's GroundTruth and for
  // the driver to report itself idle at the new bucket pose.
  ResetResult Reset(uint32_t episode, const std::string& rock_id, uint64_t seed, std::chrono::milliseconds timeout);

  // Sends one RELATIVE command (issued at the driver's last stamp) and waits
  // for its completion; returns the completing state.
  std::optional<rockex_BucketState> Relative(double dx_m, double dz_m, double dtheta_rad, double duration_s,
                                             std::chrono::milliseconds timeout);

  // Takes everything available from every reader into the logs below.
  void Drain();
  // Drains until `pred` holds or the timeout passes.
  template <class Pred>
  bool DrainUntil(Pred pred, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      Drain();
      if (pred()) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      states_.WaitForData(std::chrono::milliseconds(5));
    }
  }

  std::vector<rockex_GroundTruth> truth;
  std::vector<rockex_RockPose> poses;
  std::vector<rockex_BucketState> states;
  std::vector<rockex_EpisodeEvent> events;
  std::optional<rockex_BucketState> last_state;

 private:
  dds::Participant p_;
  dds::RpcClient<rockex_SimResetRequest, rockex_SimResetReply> reset_;
  dds::Writer<rockex_BucketCommand> commands_;
  dds::Reader<rockex_BucketState> states_;
  dds::Reader<rockex_GroundTruth> truth_;
  dds::Reader<rockex_RockPose> poses_;
  dds::Reader<rockex_EpisodeEvent> events_;
  uint64_t next_command_id_ = 1;
};

}  // namespace rockex::test
