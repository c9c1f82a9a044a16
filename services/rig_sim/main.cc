// rockex-rig_sim: the physical rig as a simulation, at the real interfaces:
// ArmSetpoint in / ArmFeedback out (lock-step), NatNet frame-of-data over
// UDP (the rock, as Motive would stream it), GroundTruth, SoilProfile,
// EpisodeEvent and the SimReset rpc, all on partition rig/<rig>. The logic
// is RigCore; this file wires DDS, the UDP sender, the renderer and the logs
// to it.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "dds/endpoint.h"
#include "dds/rig_convert.h"
#include "dds/rpc_server.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "natnet/calibration.h"
#include "natnet/frame_encoder.h"
#include "natnet/udp_sender.h"
#include "natnet/version.h"
#include "services/rig_sim/rig_core.h"
#include "sim/render.h"
#include "util/cli.h"
#include "util/logging.h"

namespace {
using namespace rockex;
static_assert(rig_sim::kResetOk == rockex_SIM_RESET_OK && rig_sim::kResetBadRequest == rockex_SIM_RESET_BAD_REQUEST &&
              rig_sim::kResetNotSettled == rockex_SIM_RESET_NOT_SETTLED);
using namespace rockex::rig_sim;
using Clock = std::chrono::steady_clock;

struct UsageError : std::invalid_argument, util::UsageErrorTag {
  using std::invalid_argument::invalid_argument;
};

struct Options {
  bool small = false;
  int grains = 0;
  std::string cache_dir;
  double rock_x_m = std::nan("");
  // Start-up scenario (episode 0).
  std::string soil = "flat";
  std::string rock = "train_large";
  uint64_t seed = 1;
  // Mocap.
  std::string natnet_dest = "127.0.0.1:1511";
  std::string natnet_version = "4.1";
  std::string calibration_file;
  std::string multicast_interface;
  int multicast_ttl = 1;
  double idle_flush_ms = 2.0;
  double idle_repeat_ms = 100.0;
  bool no_mocap = false;
  // Rendering.
  std::string render_dir;
  int render_width_px = 1200;
  std::string server_id;
  RigConfig rig;
};

std::string DefaultCacheDir() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') {
    return (std::filesystem::path(x) / "rockex").string();
  }
  return "/tmp/rockex-soil-cache";
}

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void ToDds(const ArmFeedback& f, rockex_ArmFeedback& d) {
  d.seq = f.seq;
  d.stamp_ns = f.stamp_ns;
  d.x_m = f.pose.x_m;
  d.z_m = f.pose.z_m;
  d.theta_rad = f.pose.theta_rad;
  d.fault = f.fault;
  dds::CopyString(d.reason, f.reason);
}

void ToDds(const TruthOut& t, rockex_GroundTruth& d) {
  d.stamp_ns = t.stamp_ns;
  d.episode = t.episode;
  d.rock_x_m = t.rock.x_m;
  d.rock_z_m = t.rock.z_m;
  d.rock_theta_rad = t.rock.theta_rad;
  d.rock_length_m = t.rock_length_m;
  d.bucket_x_m = t.bucket.x_m;
  d.bucket_z_m = t.bucket.z_m;
  d.bucket_theta_rad = t.bucket.theta_rad;
  d.rock_in_bucket = t.rock_in_bucket;
  d.rock_clearance_m = t.rock_clearance_m;
  d.at_rest = t.at_rest;
}

ResetRequest FromDds(const rockex_SimResetRequest& r) {
  ResetRequest q;
  q.episode = r.episode;
  q.soil = r.soil == rockex_SOIL_DISTURBED ? sim::SoilCondition::kDisturbed : sim::SoilCondition::kFlat;
  q.rock_id = r.rock_id;
  q.seed = r.seed;
  q.rock_x_m = r.rock_x_m;
  q.bucket_x_m = r.bucket_x_m;
  q.bucket_z_m = r.bucket_z_m;
  q.bucket_theta_rad = r.bucket_theta_rad;
  return q;
}

// Everything the rig publishes, behind one mutex with the core: the reset
// rpc runs on its own thread, setpoints on the main one, and World is not
// thread-safe. Publishing under the lock keeps each output in rig-time order.
class Rig {
 public:
  Rig(const Options& o, const util::CommonOptions& common, dds::Participant& p)
      : o_(o),
        core_(o.rig),
        partition_(dds::RigPartition(common.rig)),
        feedback_(p, partition_, dds::profile::Sensor(64)),
        truth_(p, partition_, dds::profile::Sensor(1024)),
        events_(p, partition_, dds::profile::Status(8)) {
    // Live view only: a rig whose permissions predate SoilProfile (an older
    // `rockex security init`) still runs, and the scene draws flat soil.
    try {
      soil_.emplace(p, partition_, dds::profile::Status(1));
    } catch (const std::exception& e) {
      spdlog::warn("no SoilProfile writer ({}); the live view draws flat soil. Under DDS Security, permissions "
                   "from before SoilProfile existed refuse it: `rockex security rotate` reissues them",
                   e.what());
    }
    if (!o.no_mocap) {
      natnet::UdpSenderOptions so;
      const auto colon = o.natnet_dest.rfind(':');
      if (colon == std::string::npos) throw UsageError("--natnet-dest must be ADDRESS:PORT");
      so.destination_address = o.natnet_dest.substr(0, colon);
      int port = 0;
      try {
        port = std::stoi(o.natnet_dest.substr(colon + 1));
      } catch (const std::exception&) {
        throw UsageError("--natnet-dest: bad port in '" + o.natnet_dest + "'");
      }
      if (port < 1 || port > 65535) throw UsageError("--natnet-dest: port out of range");
      so.destination_port = static_cast<uint16_t>(port);
      so.multicast_interface_address = o.multicast_interface;
      so.multicast_ttl = o.multicast_ttl;
      try {
        version_ = natnet::ParseNatNetVersion(o.natnet_version);
        if (!version_.IsSupported()) throw std::invalid_argument("unsupported NatNet version " + o.natnet_version);
        sender_.emplace(so);
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
    }
  }

  std::mutex& mutex() { return mutex_; }
  RigCore& core() { return core_; }

  // Under mutex().
  ResetOutcome Reset(const ResetRequest& q) {
    const bool had_scene = core_.has_scene();
    if (had_scene) Render("end");
    ResetOutcome out = core_.Reset(q);
    if (out.status == kResetBadRequest) {
      spdlog::warn("reset episode {} refused: {}", q.episode, out.error);
      return out;
    }
    const auto& r = out.result;
    spdlog::log(out.status == kResetOk ? spdlog::level::info : spdlog::level::warn,
                "reset episode {}: soil {} rock {} ({:.3f} m) seed {}: soil {} ({:.2f} s wall), rock settled in "
                "{:.2f} s sim, reset {:.2f} s wall, {} grains{}",
                out.begin.episode, out.begin.scenario, r.rock.id, r.rock.length_m, out.begin.seed,
                r.soil_from_cache ? "cached" : "settled", r.soil_settle_wall_s, r.rock_settle_sim_s, r.total_wall_s,
                r.grain_count, out.status == kResetOk ? "" : " -- NOT SETTLED");
    dds::Owned<rockex_EpisodeEvent> ev;
    dds::ToDds(out.begin, *ev);
    Write(events_, *ev, "EpisodeEvent");
    PublishTruth(out.truth);
    PublishSoil(out.soil);
    PublishFeedback(out.pose_report);
    if (out.mocap) SendMocap(*out.mocap);
    Render("begin");
    return out;
  }

  // Under mutex().
  void OnSetpoint(const rockex_ArmSetpoint& s) {
    if (s.seq == 0) {
      PublishFeedback(core_.PoseReport());
      return;
    }
    const StepOutcome out =
        core_.OnSetpoint(ArmSetpoint{s.seq, {s.x_m, s.z_m, s.theta_rad}, {s.vx_mps, s.vz_mps, s.omega_radps}, s.dt_s,
                                     static_cast<bool>(s.last)});
    if (out.feedback.fault) spdlog::warn("fault: {}", out.feedback.reason);
    PublishFeedback(out.feedback);
    if (out.truth) PublishTruth(*out.truth);
    if (out.soil) PublishSoil(*out.soil);
    if (out.mocap) SendMocap(*out.mocap);
  }

  // Under mutex(): the setpoint stream paused (RigCore::Idle).
  void Idle() {
    if (const StepOutcome out = core_.Idle(); out.mocap) SendMocap(*out.mocap);
  }

  // Under mutex().
  void Render(const char* when) {
    if (o_.render_dir.empty() || !core_.has_scene()) return;
    sim::RenderOptions ro;
    ro.width_px = o_.render_width_px;
    ro.rock_trajectory_m = core_.rock_trajectory();
    ro.bucket_trajectory_m = core_.bucket_trajectory();
    char name[96];
    std::snprintf(name, sizeof name, "ep%05u_%s.png", core_.episode(), when);
    const auto path = (std::filesystem::path(o_.render_dir) / name).string();
    try {
      sim::RenderPng(core_.world(), ro, path);
      spdlog::debug("rendered {}", path);
    } catch (const std::exception& e) {
      spdlog::error("render {} failed: {}", path, e.what());
    }
  }

  uint64_t udp_errors() const { return udp_errors_; }

 private:
  template <class T>
  void Write(dds::Writer<T>& w, const T& sample, const char* what) {
    try {
      w.Write(sample);
    } catch (const std::exception& e) {
      if (write_errors_++ == 0) spdlog::error("{} write failed: {} (further errors counted)", what, e.what());
    }
  }
  void PublishFeedback(const ArmFeedback& f) {
    dds::Owned<rockex_ArmFeedback> d;
    ToDds(f, *d);
    Write(feedback_, *d, "ArmFeedback");
  }
  void PublishTruth(const TruthOut& t) {
    rockex_GroundTruth d{};
    ToDds(t, d);
    Write(truth_, d, "GroundTruth");
  }
  void PublishSoil(const SoilProfileOut& s) {
    if (!soil_) return;
    static_assert(sizeof(rockex_SoilProfile::height_m) / sizeof(double) == kSoilProfilePoints);
    rockex_SoilProfile d{};
    d.stamp_ns = s.stamp_ns;
    d.episode = s.episode;
    d.x0_m = s.x0_m;
    d.dx_m = s.dx_m;
    std::copy_n(s.height_m.begin(), std::min(s.height_m.size(), kSoilProfilePoints), d.height_m);
    Write(*soil_, d, "SoilProfile");
  }
  void SendMocap(const natnet::Frame& f) {
    if (!sender_) return;
    natnet::EncodeFrameOfDataInto(f, version_, datagram_);
    try {
      sender_->Send(datagram_);
    } catch (const std::exception& e) {
      if (udp_errors_++ == 0) spdlog::error("NatNet send failed: {} (further errors counted)", e.what());
    }
  }

  const Options& o_;
  std::mutex mutex_;
  RigCore core_;
  std::string partition_;
  dds::Writer<rockex_ArmFeedback> feedback_;
  dds::Writer<rockex_GroundTruth> truth_;
  std::optional<dds::Writer<rockex_SoilProfile>> soil_;
  dds::Writer<rockex_EpisodeEvent> events_;
  natnet::NatNetVersion version_;
  std::optional<natnet::UdpSender> sender_;
  std::vector<uint8_t> datagram_;
  uint64_t write_errors_ = 0, udp_errors_ = 0;
};

ResetRequest StartupRequest(const Options& o) {
  ResetRequest q;
  q.episode = 0;
  try {
    q.soil = sim::ParseSoilCondition(o.soil);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  q.rock_id = o.rock;
  q.seed = o.seed;
  return q;
}

int Run(Options& o, const util::CommonOptions& common) {
  if (o.small) o.rig.world = sim::SmallTestConfig();
  if (o.grains > 0) o.rig.world.soil.grain_count = o.grains;
  // 0.45 in the small pit: the default bucket start (0.30 m behind) then keeps its back plate clear of the rear wall.
  if (std::isnan(o.rock_x_m)) o.rock_x_m = o.small ? 0.45 : 0.60;
  o.rig.default_rock_x_m = o.rock_x_m;
  if (o.cache_dir.empty()) o.cache_dir = DefaultCacheDir();
  if (o.cache_dir != "none") {
    std::error_code ec;
    std::filesystem::create_directories(o.cache_dir, ec);
    if (ec) throw UsageError("cannot create --cache-dir " + o.cache_dir + ": " + ec.message());
    o.rig.world.cache_dir = o.cache_dir;
  }
  if (!o.render_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.render_dir, ec);
    if (ec) throw UsageError("cannot create --render-dir " + o.render_dir + ": " + ec.message());
  }
  try {
    o.rig.mocap.calibration = o.calibration_file.empty() ? natnet::Calibration::MotiveYUp()
                                                         : natnet::LoadCalibrationFile(o.calibration_file);
    sim::ValidateConfig(o.rig.world);
    const RigCore probe(o.rig);  // validates the rig and mocap config (an empty world is cheap)
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  dds::Participant p(common.domain, common.dds_config);
  Rig rig(o, common, p);
  const std::string partition = dds::RigPartition(common.rig);
  {
    std::lock_guard lock(rig.mutex());
    const ResetOutcome r = rig.Reset(StartupRequest(o));
    if (r.status == kResetBadRequest) throw UsageError("start-up scenario: " + r.error);
  }
  const std::string server_id = o.server_id.empty() ? "rig_sim/" + common.rig : o.server_id;
  dds::RpcOptions ro;
  ro.dispatch = dds::RpcOptions::Dispatch::kThread;
  dds::RpcServer<rockex_SimResetRequest, rockex_SimResetReply> reset_server(
      p, partition, server_id,
      [&rig](const rockex_SimResetRequest& req, rockex_SimResetReply& rep) {
        std::lock_guard lock(rig.mutex());
        const ResetOutcome out = rig.Reset(FromDds(req));
        rep.status = out.status;
        dds::CopyString(rep.error, out.error);
        if (out.status == kResetBadRequest) return;
        const auto& s = out.result.state;
        rep.rock_x_m = s.rock.x_m;
        rep.rock_z_m = s.rock.z_m;
        rep.rock_theta_rad = s.rock.theta_rad;
        rep.rock_length_m = s.rock_length_m;
        rep.soil_surface_z_m = out.result.soil_surface_z_m;
        rep.settle_wall_s = out.result.soil_settle_wall_s;
      },
      ro);
  reset_server.Start();

  dds::Reader<rockex_ArmSetpoint> setpoints(p, partition, dds::profile::Command());
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(setpoints.condition(), 1);
  ws.Attach(guard.get(), 2);
  spdlog::info("started: server '{}', {} grains, pit {:.2f} m, mocap {} at {:.1f} Hz rig time (NatNet {}, body {}, "
               "noise {} m / {} rad, dropout {}), truth every {} steps, max step {} m / {} rad, cache {}",
               server_id, o.rig.world.soil.grain_count, o.rig.world.pit.length_m,
               o.no_mocap ? "off" : o.natnet_dest, o.rig.mocap.rate_hz, o.natnet_version, o.rig.mocap.body_id,
               o.rig.mocap.noise_m, o.rig.mocap.noise_rad, o.rig.mocap.dropout_prob, o.rig.truth_every_steps,
               o.rig.max_step_m, o.rig.max_step_rad, o.rig.world.cache_dir.empty() ? "off" : o.rig.world.cache_dir);
  // The test harness and scripts wait for this line.
  std::printf("ready %s\n", server_id.c_str());
  std::fflush(stdout);

  auto ms = [](double v) {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double, std::milli>(v));
  };
  const auto idle_flush = ms(o.idle_flush_ms), idle_repeat = ms(o.idle_repeat_ms);
  const auto t0 = Clock::now();
  const double cpu0 = CpuSeconds();
  // Idle outputs (RigCore::Idle) once the stream has paused for idle_flush,
  // then every idle_repeat while it stays paused: a lost datagram of the
  // step-end frame is replaced instead of starving the estimator.
  bool stepped = false;  // a setpoint since the last idle output
  while (!dds::Shutdown::Requested()) {
    std::chrono::nanoseconds timeout = std::chrono::milliseconds(200);
    if (o.idle_flush_ms > 0) timeout = stepped ? idle_flush : std::min(timeout, idle_repeat);
    const auto tokens = ws.Wait(timeout);
    bool got = false;
    for (auto& s : setpoints.Take(64)) {
      if (!s.valid()) continue;
      got = true;
      std::lock_guard lock(rig.mutex());
      if (!rig.core().has_scene()) continue;
      rig.OnSetpoint(*s);
    }
    if (got) {
      stepped = true;
    } else if (tokens.empty() && o.idle_flush_ms > 0) {
      std::lock_guard lock(rig.mutex());
      rig.Idle();
      stepped = false;
    }
  }
  reset_server.Stop();
  std::lock_guard lock(rig.mutex());
  rig.Render("end");
  const auto& c = rig.core().counters();
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double sim_s = static_cast<double>(rig.core().clock_ns()) * 1e-9;
  spdlog::info("stopped: {} steps, {:.3f} s rig time in {:.3f} s wall ({:.3f} s cpu, {:.3f} s in physics), {} faults, "
               "{} resets, {} mocap frames ({} dropouts), {} UDP errors",
               c.steps, sim_s, wall, CpuSeconds() - cpu0, c.step_wall_s, c.faults, c.resets,
               rig.core().mocap_counters().frames, rig.core().mocap_counters().dropouts, rig.udp_errors());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex rig simulator: granular pit + rock + bucket at the rig's real interfaces", "rockex-rig_sim"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  RigConfig& r = o.rig;
  app.add_flag("--small", o.small, "small fast pit (sim::SmallTestConfig: 0.6 m, 450 grains; rock at x = 0.45 m)");
  app.add_option("--grains", o.grains, "grain count (0: the pit's default)")->check(CLI::Range(0, 20000));
  app.add_option("--cache-dir", o.cache_dir,
                 "settled-soil cache directory (created); 'none': memory only; default $XDG_CACHE_HOME/rockex or "
                 "/tmp/rockex-soil-cache");
  app.add_option("--rock-x-m", o.rock_x_m, "rock placement when a reset leaves it NaN (default 0.60, 0.45 with --small)");
  app.add_option("--soil", o.soil, "start-up scenario soil: flat | disturbed")->capture_default_str();
  app.add_option("--rock", o.rock, "start-up scenario rock id (or random)")->capture_default_str();
  app.add_option("--seed", o.seed, "start-up scenario seed")->capture_default_str();
  app.add_option("--max-step-m", r.max_step_m, "refuse a setpoint further than this from the bucket (m)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--max-step-rad", r.max_step_rad, "same for the bucket angle (rad)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--truth-every-steps", r.truth_every_steps, "GroundTruth every N servo steps (and after each reset)")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  app.add_option("--natnet-dest", o.natnet_dest, "NatNet data destination ADDRESS:PORT (unicast or multicast group)")
      ->capture_default_str();
  app.add_option("--natnet-version", o.natnet_version, "NatNet bitstream version to encode (3.0 .. 5.x)")
      ->capture_default_str();
  app.add_option("--multicast-interface", o.multicast_interface, "multicast: local interface address to send from");
  app.add_option("--multicast-ttl", o.multicast_ttl, "multicast hop limit")->check(CLI::Range(0, 255))->capture_default_str();
  app.add_option("--mocap-rate-hz", r.mocap.rate_hz, "mocap frame rate, of simulated (rig) time")
      ->check(CLI::Range(0.001, 10000.0))
      ->capture_default_str();
  app.add_option("--body-id", r.mocap.body_id, "the rock's NatNet rigid-body id")->capture_default_str();
  app.add_option("--mocap-noise-m", r.mocap.noise_m, "Gaussian noise std dev on rock x, z (m)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--mocap-noise-rad", r.mocap.noise_rad, "Gaussian noise std dev on rock theta (rad)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--mocap-seed", r.mocap.seed, "seed of the mocap noise and dropouts")->capture_default_str();
  app.add_option("--dropout-prob", r.mocap.dropout_prob, "per-frame probability the rock is not tracked (occlusion)")
      ->check(CLI::Range(0.0, 1.0))
      ->capture_default_str();
  app.add_option("--calibration", o.calibration_file, "mocap-to-world calibration file (natnet/calibration.h); "
                                                      "default: Motive Y-up. Give the bridge the same one.");
  app.add_option("--idle-flush-ms", o.idle_flush_ms,
                 "send a mocap frame (and the ground truth) at the current rig time when no setpoint came for this long "
                 "(wall ms; 0: off)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--idle-repeat-ms", o.idle_repeat_ms,
                 "while no setpoint comes, repeat the current mocap frame this often (wall ms)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_flag("--no-mocap", o.no_mocap, "do not stream NatNet");
  app.add_option("--render-dir", o.render_dir, "write epNNNNN_begin.png / _end.png of the scene at each reset / episode end");
  app.add_option("--render-width", o.render_width_px, "render width (px)")->check(CLI::Range(100, 8000))->capture_default_str();
  app.add_option("--server-id", o.server_id, "reset rpc server id (default rig_sim/<rig>)");
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("rig_sim", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    std::cerr << "rockex-rig_sim: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
