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
// are stopped at the end, the recorder last (its summary is printed). The
// rig is driven through cli::RigSession (rig_session.h).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>

#include "cli/collect_plan.h"
#include "cli/command.h"
#include "cli/rig_session.h"
#include "cli/rig_stack.h"
#include "dds/types.h"
#include "dds/waitset.h"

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

// --limits and --offset-x, checked by building a plan from them.
struct PlanInputs {
  cli::StepLimits limits;
  double offset_min_m = 0.0, offset_max_m = 0.0;
};

// What the rig says about an episode's scene once it is reset.
struct Scene {
  double rock_x_m = std::nan("");    // the measured rock when there is one, else rig_sim's placement
  double rock_length_m = 0.0;
  double surface_z_m = std::nan("");
};

struct EpisodeCounts {
  int done = 0, refusals = 0;
  bool aborted = false;
};

// Step 0: the options. Throws std::invalid_argument with the message for
// the user.
PlanInputs CheckOptions(const CollectOptions& o) {
  auto fail = [](const std::string& m) { throw std::invalid_argument(m); };
  if (o.rocks.empty()) fail("--rocks is empty");
  if (o.manual_reset && o.spawn_rig) fail("--manual-reset and --spawn-rig exclude each other");
  if ((o.spawn_rig || o.spawn_recorder) && o.out.empty()) fail("--out is required with --spawn-rig/--spawn-recorder");
  if (o.soil != "flat" && o.soil != "disturbed") fail("--soil must be flat or disturbed");
  PlanInputs in;
  const auto l = cli::ParseNumberList(o.limits, 3, "--limits");
  in.limits.dx_max_m = l[0];
  in.limits.dz_max_m = l[1];
  in.limits.dtheta_max_rad = l[2];
  const auto off = cli::ParseNumberList(o.offset_x, 2, "--offset-x");
  in.offset_min_m = off[0];
  in.offset_max_m = off[1];
  cli::CollectPlan probe(in.limits, {}, in.offset_min_m, in.offset_max_m, o.seed);
  return in;
}

// The recorder (it must hear the rig's first samples), then the rig, as one
// RigStack (logs in OUT/logs/); none without --spawn-rig/--spawn-recorder.
std::unique_ptr<cli::RigStack> StartStack(const CollectOptions& o, const util::CommonOptions& common) {
  if (!o.spawn_rig && !o.spawn_recorder) return nullptr;
  cli::RigStackOptions ro;
  ro.bin_dir = o.bin_dir;
  ro.domain = common.domain;
  ro.rig = common.rig;
  ro.log_dir = o.out + "/logs";
  ro.log_level = common.log_level;
  ro.dds_config = common.dds_config;
  ro.spawn_model_server = false;
  ro.rig_services = o.spawn_rig;
  ro.estimator = false;
  ro.optimizer = false;
  ro.recorder = true;
  ro.record_dir = o.out;
  ro.recorder_args = o.recorder_args;
  ro.small_pit = o.sim_small;
  ro.rig_sim_args = {"--truth-every-steps", std::to_string(o.truth_every_steps), "--rock", o.rocks.front(),
                     "--seed", std::to_string(o.seed), "--soil", o.soil};
  ro.rig_sim_args.insert(ro.rig_sim_args.end(), o.sim_args.begin(), o.sim_args.end());
  auto stack = std::make_unique<cli::RigStack>(ro);
  stack->Start();
  return stack;
}

// Stops the stack, the recorder last, and prints its summary.
void StopStack(std::unique_ptr<cli::RigStack>& stack) {
  if (!stack) return;
  stack->Stop();
  if (const auto& end = stack->recorder_end()) {
    std::cout << "recorder " << (end->summary.empty() ? std::string("(no summary)") : end->summary) << ", exit "
              << (end->exit_code >= 0 ? std::to_string(end->exit_code) : std::string("?")) << "\n";
  }
  stack.reset();
}

// Step 1: the arm driver (and the recorder) read commands, rig_sim answers
// resets, the arm has said where the bucket is. Throws std::runtime_error.
void Connect(cli::RigSession& rig, const CollectOptions& o, bool recorder) {
  if (!rig.WaitForCommandReaders(recorder ? 2 : 1, 30s)) {
    throw std::runtime_error("no arm driver (BucketCommand reader) matched");
  }
  if (recorder && !rig.WaitForEventReaders(1, 10s)) throw std::runtime_error("recorder did not match EpisodeEvent");
  if (!o.manual_reset && !rig.WaitForResetServer(std::chrono::seconds(static_cast<int>(o.reset_timeout_s)))) {
    throw std::runtime_error("no rig_sim answers SimReset (or use --manual-reset)");
  }
  if (!rig.WaitForState(30s)) throw std::runtime_error("no BucketState from the arm driver");
}

// Step 2a: rig_sim resets the scene; the arm driver adopts the reset pose
// from rig_sim's pose report and publishes it at once, the bridge forwards
// the reset's frame.
Scene ResetBySimulator(cli::RigSession& rig, const CollectOptions& o, const cli::ResetSpec& spec) {
  auto r = rig.Reset(spec, std::chrono::seconds(static_cast<int>(o.reset_timeout_s)));
  if (!r.ok() && r.status != dds::RpcStatus::kServerError) {
    throw std::runtime_error(std::string("reset failed: ") + dds::ToString(r.status) + " " + r.error);
  }
  if (r.reply->status == rockex_SIM_RESET_BAD_REQUEST) {
    throw std::runtime_error(std::string("reset refused: ") + r.reply->error);
  }
  if (r.reply->status != rockex_SIM_RESET_OK) {
    std::cerr << "collect: episode " << spec.episode << ": " << r.reply->error << " (continuing)\n";
  }
  Scene scene;
  scene.rock_x_m = r.reply->rock_x_m;
  scene.rock_length_m = r.reply->rock_length_m;
  scene.surface_z_m = r.reply->soil_surface_z_m;
  if (!rig.AwaitScene(spec.episode, 30s)) {
    throw std::runtime_error("episode " + std::to_string(spec.episode) +
                             ": no BEGIN, bucket state and rock pose of the new scene within 30 s");
  }
  return scene;
}

// Step 2b: an operator resets a real rig; collect publishes the BEGIN.
// nullopt when the operator ends the collection (end of stdin).
std::optional<Scene> ResetByOperator(cli::RigSession& rig, const CollectOptions& o, const cli::ResetSpec& spec,
                                     int e) {
  std::cout << "episode " << spec.episode << ": reset the rig with rock '" << spec.rock_id
            << "' and press Enter (Ctrl-D to stop)" << std::endl;
  std::string line;
  if (!std::getline(std::cin, line)) return std::nullopt;
  Scene scene;
  scene.rock_length_m = e < static_cast<int>(o.rock_lengths.size())
                            ? o.rock_lengths[static_cast<std::size_t>(e) % o.rock_lengths.size()]
                            : 0.0;
  rig.Poll(500ms);
  rig.StartScene((*rig.state())->stamp_ns);
  for (int i = 0; i < 10 && !rig.rock(); ++i) rig.Poll(100ms);
  rig.BeginEpisode({spec.episode, (*rig.state())->stamp_ns, o.soil, spec.rock_id, scene.rock_length_m, spec.seed});
  return scene;
}

// Steps 3-4: the approach (ABSOLUTE, to just behind the rock) and the
// random increments, each awaited.
EpisodeCounts Move(cli::RigSession& rig, cli::CollectPlan& plan, const Scene& scene, const CollectOptions& o,
                   uint32_t episode) {
  EpisodeCounts c;
  const auto command_timeout = std::chrono::duration<double>(o.command_timeout_s);
  const auto timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(command_timeout);
  std::string why;
  const auto& s0 = *rig.state();
  if (!std::isnan(scene.rock_x_m)) {
    const cli::BucketPose target = plan.ApproachTarget(scene.rock_x_m, scene.rock_length_m, s0->z_m);
    const double dist = std::hypot(target.x_m - s0->x_m, target.z_m - s0->z_m);
    const double duration = std::max(1.0, std::ceil(dist / o.approach_speed_mps));
    const uint64_t id = rig.Send(rockex_COMMAND_ABSOLUTE, target.x_m, target.z_m, target.theta_rad, duration);
    const auto res = rig.Await(id, timeout, &why);
    if (res == cli::CommandResult::kRefused) {
      ++c.refusals;
      std::cerr << "collect: episode " << episode << ": approach refused: " << why << "\n";
    } else if (res != cli::CommandResult::kCompleted) {
      c.aborted = true;
    }
  }
  for (int k = 0; k < o.steps && !c.aborted; ++k) {
    const auto& s = *rig.state();
    const cli::Increment u = plan.NextIncrement({s->x_m, s->z_m, s->theta_rad});
    const uint64_t id = rig.Send(rockex_COMMAND_RELATIVE, u.dx_m, u.dz_m, u.dtheta_rad, o.step_s);
    const auto res = rig.Await(id, timeout, &why);
    if (res == cli::CommandResult::kCompleted) {
      ++c.done;
    } else if (res == cli::CommandResult::kRefused) {
      ++c.refusals;
      std::cerr << "collect: episode " << episode << " step " << k + 1 << " refused: " << why << "\n";
    } else {
      std::cerr << "collect: episode " << episode << " step " << k + 1 << ": " << cli::ToString(res) << "\n";
      c.aborted = true;
    }
  }
  if (c.aborted && rig.state() && (*rig.state())->mode == rockex_BUCKET_MOVING) {
    rig.Send(rockex_COMMAND_STOP, 0, 0, 0, 0);
  }
  return c;
}

// Episodes on a connected rig; the process's exit code.
int CollectEpisodes(cli::RigSession& rig, const CollectOptions& o, const PlanInputs& in) {
  cli::CaptureBox box;
  box.theta_min_rad = -o.theta_max_rad;
  box.theta_max_rad = o.theta_max_rad;
  box.x_max_m = std::isnan(o.x_max_m) ? (o.sim_small ? 0.6 : 1.0) - cli::kCaptureToEdgeM - 0.04 : o.x_max_m;
  const auto t_all = Clock::now();
  int total_rows = 0, total_refusals = 0, episodes_done = 0;
  bool aborted = false;
  for (int e = 0; e < o.episodes && !aborted; ++e) {
    cli::ResetSpec spec;
    spec.episode = static_cast<uint32_t>(o.first_episode + e);
    spec.soil = o.soil;
    spec.rock_id = o.rocks[static_cast<std::size_t>(e) % o.rocks.size()];
    spec.seed = o.seed * 1000003ULL + spec.episode;
    const auto t_ep = Clock::now();
    std::optional<Scene> scene;
    if (o.manual_reset) {
      scene = ResetByOperator(rig, o, spec, e);
      if (!scene) break;
    } else {
      scene = ResetBySimulator(rig, o, spec);
    }
    if (rig.rock()) scene->rock_x_m = (*rig.rock())->x_m;  // the measured rock when there is one
    const auto& s0 = *rig.state();
    if (std::isnan(scene->surface_z_m)) scene->surface_z_m = s0->z_m - 0.02;
    box.z_min_m = scene->surface_z_m - o.z_below_m;
    box.z_max_m = scene->surface_z_m + o.z_above_m;
    cli::CollectPlan plan(in.limits, box, in.offset_min_m, in.offset_max_m, spec.seed);
    const EpisodeCounts c = Move(rig, plan, *scene, o, spec.episode);
    aborted = c.aborted;
    rig.EndEpisode({spec.episode, (*rig.state())->stamp_ns, o.soil, spec.rock_id, scene->rock_length_m, spec.seed},
                   aborted ? "aborted" : "");
    total_rows += c.done;
    total_refusals += c.refusals;
    if (!aborted) ++episodes_done;
    const double ep_s = std::chrono::duration<double>(Clock::now() - t_ep).count();
    const double all_s = std::chrono::duration<double>(Clock::now() - t_all).count();
    std::printf("episode %d/%d rock %s: %d/%d steps, %d refusals, %.1f s (total %.1f s)%s\n", e + 1, o.episodes,
                spec.rock_id.c_str(), c.done, o.steps, c.refusals, ep_s, all_s, aborted ? " ABORTED" : "");
    std::fflush(stdout);
  }
  rig.Flush(5s);
  std::printf("collected %d episodes, %d completed steps, %d refusals in %.1f s%s%s\n", episodes_done, total_rows,
              total_refusals, std::chrono::duration<double>(Clock::now() - t_all).count(),
              o.out.empty() ? "" : "; recordings in ", o.out.c_str());
  std::fflush(stdout);
  return aborted ? 1 : 0;
}

int RunCollect(const CollectOptions& o, const util::CommonOptions& common) {
  PlanInputs in;
  try {
    in = CheckOptions(o);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rockex collect: error: " << e.what() << "\n";
    return util::kUsageError;
  }
  if (!o.out.empty()) std::filesystem::create_directories(o.out);
  dds::Shutdown::Install();
  std::unique_ptr<cli::RigStack> stack = StartStack(o, common);
  struct StopGuard {
    std::unique_ptr<cli::RigStack>& s;
    ~StopGuard() { StopStack(s); }
  } stop_guard{stack};
  // Command ids from the wall clock: a collection's commands never reuse an
  // earlier collection's on the same rig.
  cli::RigSessionOptions so;
  so.source = "collect";
  so.first_command_id = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                                  std::chrono::system_clock::now().time_since_epoch())
                                                  .count()) +
                        1;
  so.resets = !o.manual_reset;
  so.watch_scene = true;
  dds::Participant p(common.domain, common.dds_config);
  cli::RigSession rig(p, common.rig, so);
  Connect(rig, o, stack != nullptr);
  return CollectEpisodes(rig, o, in);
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
