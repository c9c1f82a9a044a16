// rockex-arm_driver: BucketCommand (DDS) -> servo setpoints to an arm
// backend (rig_sim over DDS, or the in-process loopback) -> BucketState.
// The logic is ArmDriverCore; this file only wires DDS, the backend and the
// clock to it.
#include <chrono>
#include <fstream>
#include <sstream>
#include <cmath>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "dds/endpoint.h"
#include "dds/rig_convert.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "services/arm_driver/arm_driver_core.h"
#include "services/arm_driver/loopback_backend.h"
#include "services/arm_driver/servo_loop.h"
#include "services/arm_driver/sim_backend.h"
#include "services/arm_driver/ur_config.h"
#include "services/arm_driver/ur_rtde_backend.h"
#include "util/cli.h"
#include "util/logging.h"
#include "util/ready.h"

namespace {
using namespace rockex;
using namespace rockex::arm_driver;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string backend = "sim";
  double servo_hz = 125.0;
  ArmPose start;
  bool loopback_realtime = false;
  double idle_state_period_s = 1.0;
  std::string ur_config;
  DriverConfig config;
};

// The command as the core takes it: the one rig::BucketCommand and its
// writer; nullopt (with `error` set) for a kind the IDL does not name.
std::optional<Command> FromDds(const rockex_BucketCommand& m, uint64_t writer, std::string& error) {
  const std::optional<rig::BucketCommand> c = dds::FromDds(m, error);
  if (!c) return std::nullopt;
  return Command{c->command_id, writer, c->kind, c->dx_m, c->dz_m, c->dtheta_rad, c->duration_s, c->issued_ns,
                 c->source};
}

// The arm's state as the one rig::BucketState (its converter is dds::ToDds).
rig::BucketState ToBucketState(const DriverState& s) {
  rig::BucketState b;
  b.stamp_ns = s.stamp_ns;
  b.x_m = s.pose.x_m;
  b.z_m = s.pose.z_m;
  b.theta_rad = s.pose.theta_rad;
  b.vx_mps = s.velocity.vx_mps;
  b.vz_mps = s.velocity.vz_mps;
  b.omega_radps = s.velocity.omega_radps;
  b.mode = s.mode;
  b.active_command_id = s.active_command_id;
  b.last_completed_command_id = s.last_completed_command_id;
  b.last_rejected_command_id = s.last_rejected_command_id;
  b.reason = s.reason;
  return b;
}

// The UR backend from its config file, checked against the driver's limits
// (std::invalid_argument: exit 2).
std::unique_ptr<ArmBackend> MakeUrBackend(const Options& o) {
  if (o.ur_config.empty()) throw std::invalid_argument("--backend ur-rtde needs --ur-config FILE");
  UrConfig ur = LoadUrConfig(o.ur_config);
  CheckAgainstDriver(ur, o.config);
  std::ifstream in(ur.program_path);
  if (!in) throw std::invalid_argument("UR program " + ur.program_path + " cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  std::string program = RenderProgram(text.str(), ur);
  spdlog::info("UR: {} (RTDE {}, script port {}{}), workspace x [{}, {}] z [{}, {}] theta [{}, {}]", ur.host,
               ur.rtde_port, ur.script_port, ur.send_program ? ", program sent at connect" : ", program on the pendant",
               ur.workspace.x_min_m, ur.workspace.x_max_m, ur.workspace.z_min_m, ur.workspace.z_max_m,
               ur.workspace.theta_min_rad, ur.workspace.theta_max_rad);
  return std::make_unique<UrRtdeBackend>(std::move(ur), std::move(program));
}

int Run(const Options& o, const util::CommonOptions& common) {
  ArmDriverCore core(o.config);  // validates the configuration (std::invalid_argument -> exit 2)
  dds::Participant p(common.domain, common.dds_config);
  const std::string partition = dds::RigPartition(common.rig);
  dds::Writer<rockex_BucketState> state_writer(p, partition, dds::profile::Sensor(64));
  dds::Reader<rockex_BucketCommand> commands(p, partition, dds::profile::Command());
  std::unique_ptr<ArmBackend> backend;
  if (o.backend == "sim") {
    backend = std::make_unique<SimBackend>(p, partition);
  } else if (o.backend == "ur-rtde") {
    backend = MakeUrBackend(o);
  } else {
    backend = std::make_unique<LoopbackBackend>(o.start, o.loopback_realtime);
  }
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(commands.condition(), 1);
  ws.Attach(guard.get(), 2);
  const ArmLimits& L = o.config.limits;
  const Workspace& W = o.config.workspace;
  spdlog::info("started: backend={} servo {:.1f} Hz, v_max {} m/s, omega_max {} rad/s, a_max {} m/s^2, "
               "alpha_max {} rad/s^2, workspace x [{}, {}] z [{}, {}] theta [{}, {}]",
               backend->name(), o.servo_hz, L.v_max_mps, L.omega_max_radps, L.a_max_mps2, L.alpha_max_radps2,
               W.x_min_m, W.x_max_m, W.z_min_m, W.z_max_m, W.theta_min_rad, W.theta_max_rad);

  rig::BucketMode last_mode = core.state().mode;
  auto last_publish = Clock::now();
  auto publish = [&](const DriverState& s) {
    dds::Owned<rockex_BucketState> b;
    dds::ToDds(ToBucketState(s), *b);
    try {
      state_writer.Write(*b);
    } catch (const std::exception& e) {
      spdlog::error("BucketState write failed: {}", e.what());
    }
    last_publish = Clock::now();
    if (s.mode != last_mode) {
      const bool bad = s.mode == rig::BucketMode::kHolding || s.mode == rig::BucketMode::kFault;
      spdlog::log(bad ? spdlog::level::warn : spdlog::level::info, "mode {} -> {}{}{}", ToString(last_mode),
                  ToString(s.mode), s.reason.empty() ? "" : ": ", s.reason);
      last_mode = s.mode;
    }
  };

  ServoLoop loop(core, *backend, [&](std::chrono::milliseconds t) { ws.Wait(t); });
  bool shutting_down = false;
  bool announced = false;
  Clock::time_point shutdown_deadline;
  const auto t_start = Clock::now();
  uint64_t refused_samples = 0;  // commands with an enum the IDL does not name
  while (true) {
    const auto now = Clock::now();
    if (dds::Shutdown::Requested()) {
      if (!shutting_down) {
        shutting_down = true;
        shutdown_deadline = now + std::chrono::seconds(3);
        core.RequestStop("shutdown");
      }
      if (!core.busy()) break;
      if (now > shutdown_deadline) {
        spdlog::warn("shutdown: arm did not come to rest within 3 s; exiting anyway");
        break;
      }
    }
    for (auto& r : commands.Take()) {
      if (!r.valid()) continue;
      std::string error;
      const std::optional<Command> checked = FromDds(*r, r.info.publication_handle, error);
      if (!checked) {  // a peer's bad enum: refused, counted, logged once; never executed
        if (refused_samples++ == 0) spdlog::warn("refused a command (logged once, counted): {}", error);
        continue;
      }
      const Command& c = *checked;
      const SubmitResult res = loop.Submit(c);
      if (res.outcome == SubmitOutcome::kRejected) {
        spdlog::warn("rejected command {} ({} from '{}'): {}", c.command_id, rig::ToString(c.kind), c.source,
                     res.reason);
      } else if (res.outcome == SubmitOutcome::kIgnored) {
        spdlog::debug("ignored command {}: {}", c.command_id, res.reason);
      } else {
        spdlog::debug("accepted command {} ({} from '{}')", c.command_id, rig::ToString(c.kind), c.source);
      }
    }
    loop.Step();
    for (const auto& e : backend->TakeEvents()) spdlog::warn("{}: {}", backend->name(), e);
    if (!announced && core.ready()) {
      announced = true;
      util::AnnounceReady("arm_driver");
    }
    for (const auto& s : core.TakeStates()) publish(s);
    if (!core.busy() && core.ready() &&
        Clock::now() - last_publish > std::chrono::duration<double>(o.idle_state_period_s)) {
      publish(core.state());  // heartbeat: late joiners learn the pose
    }
  }
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  spdlog::info("stopped: {} setpoints in {:.1f} s, {} duplicate commands ignored, {} refused (a kind the IDL does not name)",
               loop.setpoints(), wall_s, core.ignored_commands(), refused_samples);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex arm driver: bucket commands -> smooth servo setpoints within limits", "rockex-arm_driver"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  DriverConfig& c = o.config;
  app.add_option("--backend", o.backend,
                 "sim (rig_sim over DDS) | loopback (in-process test/dry-run arm) | ur-rtde (a Universal Robots arm)")
      ->check(CLI::IsMember({"sim", "loopback", "ur-rtde"}))
      ->capture_default_str();
  app.add_option("--ur-config", o.ur_config, "ur-rtde: the arm's config file (JSON, see deploy/rig/ur10e.json)");
  app.add_option("--servo-hz", o.servo_hz, "servo rate (Hz); setpoint period 1/servo-hz")
      ->check(CLI::Range(1.0, 10000.0))
      ->capture_default_str();
  app.add_option("--v-max", c.limits.v_max_mps, "max |vx|, |vz| (m/s)")->check(util::Positive())->capture_default_str();
  app.add_option("--omega-max", c.limits.omega_max_radps, "max |omega| (rad/s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--a-max", c.limits.a_max_mps2, "max |ax|, |az| (m/s^2)")->check(util::Positive())->capture_default_str();
  app.add_option("--alpha-max", c.limits.alpha_max_radps2, "max angular acceleration (rad/s^2)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--x-min", c.workspace.x_min_m, "workspace box (m)")->capture_default_str();
  app.add_option("--x-max", c.workspace.x_max_m, "workspace box (m)")->capture_default_str();
  app.add_option("--z-min", c.workspace.z_min_m, "workspace box (m)")->capture_default_str();
  app.add_option("--z-max", c.workspace.z_max_m, "workspace box (m)")->capture_default_str();
  app.add_option("--theta-min", c.workspace.theta_min_rad, "workspace box (rad)")->capture_default_str();
  app.add_option("--theta-max", c.workspace.theta_max_rad, "workspace box (rad)")->capture_default_str();
  app.add_option("--max-command-age-s", c.max_command_age_s, "refuse commands older than this on the rig clock (s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--max-duration-s", c.max_duration_s, "refuse commands longer than this (s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--feedback-stale-periods", c.feedback_stale_periods,
                 "stop and hold after this many servo periods (wall time) without feedback")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--state-every-steps", c.state_every_steps, "publish BucketState every N setpoints while moving")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--idle-state-period-s", o.idle_state_period_s, "BucketState heartbeat at rest (wall s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--max-tracking-error-m", c.max_tracking_error_m, "stop and hold when |feedback - setpoint| exceeds (m)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--max-tracking-error-rad", c.max_tracking_error_rad, "same for theta (rad)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--start-x", o.start.x_m, "loopback: initial x (m)")->capture_default_str();
  app.add_option("--start-z", o.start.z_m, "loopback: initial z (m)")->capture_default_str();
  app.add_option("--start-theta", o.start.theta_rad, "loopback: initial theta (rad)")->capture_default_str();
  app.add_flag("--loopback-realtime", o.loopback_realtime, "loopback: pace setpoints at the servo rate (wall clock)");
  if (auto code = util::Parse(app, argc, argv)) return *code;
  c.servo_dt_s = 1.0 / o.servo_hz;
  util::SetupLogging("arm_driver", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rockex-arm_driver: error: " << e.what() << "\n";
    return util::kUsageError;
  } catch (const std::exception& e) {
    std::cerr << "rockex-arm_driver: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
