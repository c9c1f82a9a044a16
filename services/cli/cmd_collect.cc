// rockex-cli-requires: rockex_cli_core rockex_dds
// `rockex collect`: training data as in the paper (Sec. V.B). Per episode:
// reset the rig (SimReset rpc to rig_sim, or an operator with
// --manual-reset), wait until the arm driver reports the reset pose, move
// the bucket (ABSOLUTE) to just behind the rock with a random x offset, then
// --steps RELATIVE increments of 1 s with every component of u_b uniform
// within --limits (services/cli/collect_plan.h), then EpisodeEvent END.
//
// EpisodeEvent protocol: rig_sim publishes BEGIN on every reset (episode,
// scenario, rock id, rock length, seed), so collect does not (a second
// BEGIN would only duplicate it); collect publishes END after the last
// step (outcome "" = completed, "aborted" when interrupted). With
// --manual-reset there is no simulator and collect publishes BEGIN too.
//
// --spawn-rig starts the recorder and then the simulated rig (cli::RigStack:
// mocap_bridge, rig_sim, arm_driver, sharing the mocap calibration; logs in
// OUT/logs/) as child processes, --spawn-recorder only the recorder; they
// are stopped at the end, the recorder last (its summary is printed).
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>

#include "cli/command.h"
#include "cli/rig_stack.h"
#include "dds/endpoint.h"
#include "dds/rpc.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "cli/collect_plan.h"
#include "util/process.h"

namespace {
using namespace rockex;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

struct CollectOptions {
  int episodes = 10;
  int steps = 20;
  std::vector<std::string> rocks{"train_small", "train_large"};
  std::vector<double> rock_lengths;  // --manual-reset only
  std::string out;
  uint64_t seed = 1;
  // dz up to 0.02 m, so the data covers the forward half-disc of commands
  // (phi in [-pi/2, pi/2], dL_b <= 0.02 m) the capture optimizer searches:
  // with 0.01 m, steep directions at full length were never seen and the
  // optimizer exploited the GP's extrapolation there.
  std::string limits = "0.02,0.02,0.05";
  std::string offset_x = "0.0,0.04";
  std::string soil = "flat";
  double step_s = 1.0;
  double approach_speed_mps = 0.05;
  double x_max_m = std::numeric_limits<double>::quiet_NaN();
  double z_below_m = 0.01, z_above_m = 0.05;
  double theta_max_rad = 0.35;
  bool manual_reset = false;
  bool spawn_recorder = false;
  bool spawn_rig = false;
  bool sim_small = false;
  int truth_every_steps = 1;
  std::vector<std::string> sim_args;
  std::vector<std::string> recorder_args;
  std::string bin_dir;
  double command_timeout_s = 120.0;
  double reset_timeout_s = 300.0;
  int first_episode = 1;
};

std::string SelfDir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : p.parent_path().string();
}

// The newest BucketState and RockPose, read on demand.
class RigView {
 public:
  RigView(const dds::Participant& p, const std::string& partition)
      : states_(p, partition, dds::profile::Sensor(256)),
        poses_(p, partition, dds::profile::Sensor(256)),
        episodes_(p, partition, dds::profile::Status(16)) {}

  // Takes what arrived; true when a BucketState came.
  bool Poll(std::chrono::milliseconds wait) {
    states_.WaitForData(wait);
    bool got = false;
    for (auto& s : states_.TakeValid(256)) {
      last_ = std::move(s);
      got = true;
    }
    for (auto& r : poses_.TakeValid(256)) {
      // The first valid frame at or after the scene's start (a reset's frame
      // and its repeats share one stamp and pose): the rock where the episode
      // begins, whatever arrives after it.
      if (r->tracking_valid && r->stamp_ns >= scene_ns_ && (!rock_ || (*rock_)->stamp_ns < scene_ns_)) {
        rock_ = std::move(r);
      }
    }
    for (auto& e : episodes_.TakeValid(16)) {
      if (e->kind == rockex_EPISODE_BEGIN) begin_ns_[e->episode] = e->stamp_ns;
    }
    return got;
  }
  // Waits until the rig's BEGIN of `episode` has come and both the arm
  // driver's state and a rock pose are of that scene (stamped at or after
  // the BEGIN), so the approach is planned from the new scene however the
  // three streams interleave. False on timeout.
  bool AwaitScene(uint32_t episode, std::chrono::milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    while (Clock::now() < until && !dds::Shutdown::Requested()) {
      Poll(50ms);
      auto it = begin_ns_.find(episode);
      if (it == begin_ns_.end()) continue;
      scene_ns_ = it->second;
      if (rock_ && (*rock_)->stamp_ns < scene_ns_) rock_.reset();
      if (last_ && (*last_)->stamp_ns >= scene_ns_ && rock_) return true;
    }
    return false;
  }
  // A scene that began at rig time t_ns without a BEGIN of rig_sim's (an
  // operator's reset): rock poses from t_ns on.
  void StartScene(int64_t t_ns) {
    scene_ns_ = t_ns;
    if (rock_ && (*rock_)->stamp_ns < scene_ns_) rock_.reset();
  }
  const std::optional<dds::Owned<rockex_BucketState>>& state() const { return last_; }
  const std::optional<dds::Owned<rockex_RockPose>>& rock() const { return rock_; }
  dds::Reader<rockex_BucketState>& reader() { return states_; }

 private:
  dds::Reader<rockex_BucketState> states_;
  dds::Reader<rockex_RockPose> poses_;
  dds::Reader<rockex_EpisodeEvent> episodes_;
  std::optional<dds::Owned<rockex_BucketState>> last_;
  std::optional<dds::Owned<rockex_RockPose>> rock_;
  std::map<uint32_t, int64_t> begin_ns_;  // rig_sim's BEGIN stamps
  int64_t scene_ns_ = std::numeric_limits<int64_t>::min();
};

enum class CommandResult { kCompleted, kRefused, kTimeout, kInterrupted };

struct Stack {
  std::unique_ptr<cli::RigStack> rig;         // stopped first
  std::unique_ptr<util::Process> recorder;   // then this, after its summary
};

std::unique_ptr<util::Process> Spawn(const std::string& bin, std::vector<std::string> args, const std::string& log) {
  args.insert(args.begin(), bin);
  if (!std::filesystem::exists(bin)) throw std::runtime_error("cannot find " + bin + " (use --bin-dir)");
  return std::make_unique<util::Process>(args, std::vector<std::string>{}, log);
}

void StopStack(Stack& s) {
  if (s.rig) {
    s.rig->Stop();
    s.rig.reset();
  }
  if (s.recorder) {
    std::this_thread::sleep_for(300ms);  // let the last samples reach it
    s.recorder->Signal(SIGTERM);
    std::optional<std::string> summary;
    while (auto line = s.recorder->ReadLine(15s)) {
      if (line->rfind("summary", 0) == 0) summary = line;
    }
    const auto rc = s.recorder->Wait(15s);
    std::cout << "recorder " << (summary ? *summary : std::string("(no summary)")) << ", exit "
              << (rc ? std::to_string(*rc) : std::string("?")) << "\n";
  }
}

int RunCollect(const CollectOptions& o, const util::CommonOptions& common) {
  auto usage = [](const std::string& m) {
    std::cerr << "rockex collect: error: " << m << "\n";
    return util::kUsageError;
  };
  if (o.rocks.empty()) return usage("--rocks is empty");
  if (o.manual_reset && o.spawn_rig) return usage("--manual-reset and --spawn-rig exclude each other");
  if ((o.spawn_rig || o.spawn_recorder) && o.out.empty()) return usage("--out is required with --spawn-rig/--spawn-recorder");
  if (o.soil != "flat" && o.soil != "disturbed") return usage("--soil must be flat or disturbed");
  recorder::StepLimits limits;
  double off_min = 0, off_max = 0;
  try {
    const auto l = recorder::ParseNumberList(o.limits, 3, "--limits");
    limits.dx_max_m = l[0];
    limits.dz_max_m = l[1];
    limits.dtheta_max_rad = l[2];
    const auto off = recorder::ParseNumberList(o.offset_x, 2, "--offset-x");
    off_min = off[0];
    off_max = off[1];
    recorder::CollectPlan probe(limits, {}, off_min, off_max, o.seed);
  } catch (const std::invalid_argument& e) {
    return usage(e.what());
  }
  if (!o.out.empty()) std::filesystem::create_directories(o.out);
  const std::string bin_dir = o.bin_dir.empty() ? SelfDir() : o.bin_dir;
  const std::string partition = dds::RigPartition(common.rig);
  const std::vector<std::string> common_args{"--domain", std::to_string(common.domain), "--rig", common.rig,
                                             "--log-level", common.log_level};
  auto with_common = [&](std::vector<std::string> a) {
    a.insert(a.end(), common_args.begin(), common_args.end());
    if (!common.dds_config.empty()) {
      a.push_back("--dds-config");
      a.push_back(common.dds_config);
    }
    return a;
  };

  dds::Shutdown::Install();
  Stack stack;
  struct StopGuard {
    Stack& s;
    ~StopGuard() { StopStack(s); }
  } stop_guard{stack};
  const std::string log_dir = o.out.empty() ? std::string() : o.out + "/logs";
  if (!log_dir.empty() && (o.spawn_rig || o.spawn_recorder)) std::filesystem::create_directories(log_dir);
  auto log_of = [&](const std::string& n) { return log_dir.empty() ? std::string() : log_dir + "/" + n + ".log"; };

  // The recorder first (it must hear the rig's first samples), then the rig.
  if (o.spawn_rig || o.spawn_recorder) {
    std::vector<std::string> a = with_common({"--out", o.out});
    a.insert(a.end(), o.recorder_args.begin(), o.recorder_args.end());
    stack.recorder = Spawn(bin_dir + "/rockex-recorder", a, log_of("recorder"));
    if (!stack.recorder->WaitFor("recording", 20s)) throw std::runtime_error("recorder did not start");
  }
  if (o.spawn_rig) {
    cli::RigStackOptions ro;
    ro.bin_dir = bin_dir;
    ro.domain = common.domain;
    ro.rig = common.rig;
    ro.log_dir = log_dir;
    ro.log_level = common.log_level;
    ro.dds_config = common.dds_config;
    ro.spawn_model_server = false;
    ro.estimator = false;
    ro.optimizer = false;
    ro.recorder = false;  // ours, above: started first, stopped last
    ro.small_pit = o.sim_small;
    ro.rig_sim_args = {"--truth-every-steps", std::to_string(o.truth_every_steps), "--rock", o.rocks.front(),
                       "--seed", std::to_string(o.seed), "--soil", o.soil};
    ro.rig_sim_args.insert(ro.rig_sim_args.end(), o.sim_args.begin(), o.sim_args.end());
    stack.rig = std::make_unique<cli::RigStack>(ro);
    stack.rig->Start();
  }

  dds::Participant p(common.domain, common.dds_config);
  dds::Writer<rockex_BucketCommand> commands(p, partition, dds::profile::Command());
  dds::Writer<rockex_EpisodeEvent> events(p, partition, dds::profile::Status(8));
  RigView rig(p, partition);
  std::optional<dds::RpcClient<rockex_SimResetRequest, rockex_SimResetReply>> resets;
  if (!o.manual_reset) resets.emplace(p, partition);

  const uint32_t want_readers = stack.recorder ? 2 : 1;
  if (!commands.WaitForReaders(want_readers, 30s)) throw std::runtime_error("no arm driver (BucketCommand reader) matched");
  if (stack.recorder && !events.WaitForReaders(1, 10s)) throw std::runtime_error("recorder did not match EpisodeEvent");
  if (resets && !resets->WaitForServer(std::chrono::seconds(static_cast<int>(o.reset_timeout_s)))) throw std::runtime_error("no rig_sim answers SimReset (or use --manual-reset)");
  const auto t_wait = Clock::now();
  while (!rig.state() && Clock::now() - t_wait < 30s && !dds::Shutdown::Requested()) rig.Poll(200ms);
  if (!rig.state()) throw std::runtime_error("no BucketState from the arm driver");

  uint64_t next_id = static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  auto send = [&](rockex_CommandKind kind, double a, double b, double c, double duration_s) {
    dds::Owned<rockex_BucketCommand> cmd;
    cmd->command_id = ++next_id;
    cmd->kind = kind;
    cmd->dx_m = a;
    cmd->dz_m = b;
    cmd->dtheta_rad = c;
    cmd->duration_s = duration_s;
    cmd->issued_ns = (*rig.state())->stamp_ns;
    dds::CopyString(cmd->source, "collect");
    commands.Write(*cmd);
    return cmd->command_id;
  };
  auto await = [&](uint64_t id, std::string* reason) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(o.command_timeout_s);
    while (Clock::now() < deadline) {
      if (dds::Shutdown::Requested()) return CommandResult::kInterrupted;
      rig.Poll(100ms);
      const auto& s = *rig.state();
      if (s->last_completed_command_id == id) return CommandResult::kCompleted;
      if (s->last_rejected_command_id == id) {
        if (reason) *reason = s->reason;
        return CommandResult::kRefused;
      }
    }
    return CommandResult::kTimeout;
  };

  recorder::CaptureBox box;
  box.theta_min_rad = -o.theta_max_rad;
  box.theta_max_rad = o.theta_max_rad;
  box.x_max_m = std::isnan(o.x_max_m) ? (o.sim_small ? 0.6 : 1.0) - recorder::kCaptureToEdgeM - 0.04 : o.x_max_m;
  recorder::CollectPlan plan(limits, box, off_min, off_max, o.seed);
  const auto t_all = Clock::now();
  int total_rows = 0, total_refusals = 0, episodes_done = 0;
  bool aborted = false;
  for (int e = 0; e < o.episodes && !aborted; ++e) {
    const uint32_t episode = static_cast<uint32_t>(o.first_episode + e);
    const std::string rock = o.rocks[static_cast<std::size_t>(e) % o.rocks.size()];
    const uint64_t seed = o.seed * 1000003ULL + episode;
    const auto t_ep = Clock::now();
    double rock_x = std::nan(""), rock_length = 0.0, surface_z = std::nan("");
    if (resets) {
      dds::Owned<rockex_SimResetRequest> q;
      q->episode = episode;
      q->soil = o.soil == "flat" ? rockex_SOIL_FLAT : rockex_SOIL_DISTURBED;
      dds::CopyString(q->rock_id, rock);
      q->seed = seed;
      q->rock_x_m = q->bucket_x_m = q->bucket_z_m = q->bucket_theta_rad = std::nan("");
      auto r = resets->Call(*q, std::chrono::seconds(static_cast<int>(o.reset_timeout_s)));
      if (!r.ok() && r.status != dds::RpcStatus::kServerError) {
        throw std::runtime_error(std::string("reset failed: ") + dds::ToString(r.status) + " " + r.error);
      }
      if (r.reply->status == rockex_SIM_RESET_BAD_REQUEST) {
        throw std::runtime_error(std::string("reset refused: ") + r.reply->error);
      }
      if (r.reply->status != rockex_SIM_RESET_OK) std::cerr << "collect: episode " << episode << ": " << r.reply->error << " (continuing)\n";
      rock_x = r.reply->rock_x_m;
      rock_length = r.reply->rock_length_m;
      surface_z = r.reply->soil_surface_z_m;
      // The arm driver adopts the reset pose from rig_sim's pose report and
      // publishes it at once; the bridge forwards the reset's frame.
      if (!rig.AwaitScene(episode, 30s)) {
        throw std::runtime_error("episode " + std::to_string(episode) +
                                 ": no BEGIN, bucket state and rock pose of the new scene within 30 s");
      }
    } else {
      std::cout << "episode " << episode << ": reset the rig with rock '" << rock
                << "' and press Enter (Ctrl-D to stop)" << std::endl;
      std::string line;
      if (!std::getline(std::cin, line)) break;
      rock_length = e < static_cast<int>(o.rock_lengths.size()) ? o.rock_lengths[static_cast<std::size_t>(e) % o.rock_lengths.size()] : 0.0;
      rig.Poll(500ms);
      rig.StartScene((*rig.state())->stamp_ns);
      for (int i = 0; i < 10 && !rig.rock(); ++i) rig.Poll(100ms);
      dds::Owned<rockex_EpisodeEvent> ev;
      ev->episode = episode;
      ev->kind = rockex_EPISODE_BEGIN;
      ev->stamp_ns = (*rig.state())->stamp_ns;
      dds::CopyString(ev->scenario, o.soil);
      dds::CopyString(ev->rock_id, rock);
      ev->rock_length_m = rock_length;
      ev->seed = seed;
      events.Write(*ev);
    }
    if (rig.rock()) rock_x = (*rig.rock())->x_m;  // the measured rock when there is one
    const auto& s0 = *rig.state();
    if (std::isnan(surface_z)) surface_z = s0->z_m - 0.02;
    box.z_min_m = surface_z - o.z_below_m;
    box.z_max_m = surface_z + o.z_above_m;
    plan = recorder::CollectPlan(limits, box, off_min, off_max, seed);
    int refusals = 0, done = 0;
    std::string why;
    if (!std::isnan(rock_x)) {
      const recorder::BucketPose target = plan.ApproachTarget(rock_x, rock_length, s0->z_m);
      const double dist = std::hypot(target.x_m - s0->x_m, target.z_m - s0->z_m);
      const double duration = std::max(1.0, std::ceil(dist / o.approach_speed_mps));
      const uint64_t id = send(rockex_COMMAND_ABSOLUTE, target.x_m, target.z_m, target.theta_rad, duration);
      const auto res = await(id, &why);
      if (res == CommandResult::kRefused) {
        ++refusals;
        std::cerr << "collect: episode " << episode << ": approach refused: " << why << "\n";
      } else if (res != CommandResult::kCompleted) {
        aborted = true;
      }
    }
    for (int k = 0; k < o.steps && !aborted; ++k) {
      const auto& s = *rig.state();
      const recorder::Increment u = plan.NextIncrement({s->x_m, s->z_m, s->theta_rad});
      const uint64_t id = send(rockex_COMMAND_RELATIVE, u.dx_m, u.dz_m, u.dtheta_rad, o.step_s);
      const auto res = await(id, &why);
      if (res == CommandResult::kCompleted) {
        ++done;
      } else if (res == CommandResult::kRefused) {
        ++refusals;
        std::cerr << "collect: episode " << episode << " step " << k + 1 << " refused: " << why << "\n";
      } else {
        std::cerr << "collect: episode " << episode << " step " << k + 1
                  << (res == CommandResult::kTimeout ? ": timed out" : ": interrupted") << "\n";
        aborted = true;
      }
    }
    if (aborted && rig.state() && (*rig.state())->mode == rockex_BUCKET_MOVING) {
      send(rockex_COMMAND_STOP, 0, 0, 0, 0);
    }
    dds::Owned<rockex_EpisodeEvent> end;
    end->episode = episode;
    end->kind = rockex_EPISODE_END;
    end->stamp_ns = (*rig.state())->stamp_ns;
    dds::CopyString(end->scenario, o.soil);
    dds::CopyString(end->rock_id, rock);
    end->rock_length_m = rock_length;
    end->seed = seed;
    dds::CopyString(end->outcome, aborted ? "aborted" : "");
    events.Write(*end);
    total_rows += done;
    total_refusals += refusals;
    if (!aborted) ++episodes_done;
    const double ep_s = std::chrono::duration<double>(Clock::now() - t_ep).count();
    const double all_s = std::chrono::duration<double>(Clock::now() - t_all).count();
    std::printf("episode %d/%d rock %s: %d/%d steps, %d refusals, %.1f s (total %.1f s)%s\n", e + 1, o.episodes,
                rock.c_str(), done, o.steps, refusals, ep_s, all_s, aborted ? " ABORTED" : "");
    std::fflush(stdout);
  }
  dds_wait_for_acks(commands.get(), DDS_SECS(5));
  dds_wait_for_acks(events.get(), DDS_SECS(5));
  std::printf("collected %d episodes, %d completed steps, %d refusals in %.1f s%s%s\n", episodes_done, total_rows,
              total_refusals, std::chrono::duration<double>(Clock::now() - t_all).count(),
              o.out.empty() ? "" : "; recordings in ", o.out.c_str());
  std::fflush(stdout);
  return aborted ? 1 : 0;
}

const cli::Registrar kCollect{
    "collect", "collect training data: random bucket increments around a rock (paper V.B)",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<CollectOptions>();
      app.add_option("--episodes", o->episodes, "episodes (resets)")->check(util::Positive())->capture_default_str();
      app.add_option("--steps", o->steps, "random increments per episode")->check(util::Positive())->capture_default_str();
      app.add_option("--rocks", o->rocks, "rock ids, cycled over the episodes")->delimiter(',')->capture_default_str();
      app.add_option("--rock-lengths", o->rock_lengths, "--manual-reset: rock lengths (m), parallel to --rocks")
          ->delimiter(',');
      app.add_option("--out", o->out, "recording directory (for the spawned recorder)");
      app.add_option("--seed", o->seed, "seed of the scenarios and the increments")->capture_default_str();
      app.add_option("--limits", o->limits, "dx_max,dz_max,dtheta_max: dx in [0,dx_max], dz, dtheta symmetric")
          ->capture_default_str();
      app.add_option("--offset-x", o->offset_x, "a,b: cutting edge this far behind the rock's rear, uniform (m)")
          ->capture_default_str();
      app.add_option("--soil", o->soil, "flat | disturbed")->capture_default_str();
      app.add_option("--step-s", o->step_s, "duration of one increment (s)")->check(util::Positive())->capture_default_str();
      app.add_option("--approach-speed", o->approach_speed_mps, "approach move speed (m/s)")
          ->check(util::Positive())
          ->capture_default_str();
      app.add_option("--x-max", o->x_max_m, "capture point max x (m); default: pit length - 0.20 m");
      app.add_option("--z-below", o->z_below_m, "capture point min z below the soil surface (m)")->capture_default_str();
      app.add_option("--z-above", o->z_above_m, "capture point max z above the soil surface (m)")->capture_default_str();
      app.add_option("--theta-max", o->theta_max_rad, "|theta_b| bound (rad)")->capture_default_str();
      app.add_flag("--manual-reset", o->manual_reset, "real rig: prompt an operator for each reset (stdin)");
      app.add_flag("--spawn-recorder", o->spawn_recorder, "start rockex-recorder --out OUT as a child");
      app.add_flag("--spawn-rig", o->spawn_rig, "start the simulated rig (mocap_bridge, recorder, rig_sim, arm_driver)");
      app.add_flag("--sim-small", o->sim_small, "--spawn-rig: the small fast pit (rig_sim --small)");
      app.add_option("--truth-every-steps", o->truth_every_steps, "--spawn-rig: rig_sim GroundTruth period (servo steps)")
          ->capture_default_str();
      app.add_option("--sim-arg", o->sim_args, "--spawn-rig: extra rig_sim flag (repeat; --sim-arg=--mocap-noise-m=0.001)");
      app.add_option("--recorder-arg", o->recorder_args, "extra rockex-recorder flag (repeat)");
      app.add_option("--bin-dir", o->bin_dir, "where the rockex-* binaries are (default: beside rockex)");
      app.add_option("--command-timeout-s", o->command_timeout_s, "wall time a command may take")->capture_default_str();
      app.add_option("--reset-timeout-s", o->reset_timeout_s, "wall time a reset may take")->capture_default_str();
      app.add_option("--first-episode", o->first_episode, "number of the first episode")->capture_default_str();
      return [o, &common] {
        try {
          return RunCollect(*o, common);
        } catch (const std::exception& e) {
          std::cerr << "rockex collect: error: " << e.what() << "\n";
          return 1;
        }
      };
    }};
}  // namespace
