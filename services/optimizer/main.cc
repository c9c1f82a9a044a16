// rockex-optimizer: the 3-stage capture controller (paper Fig. 3, eq. 20-22)
// as a DDS service. RockEstimate, BucketState and EpisodeEvent of one rig
// in; BucketCommand and ControllerState out, one command in flight at a
// time. The logic is OptimizerCore; this file only wires DDS and the clock.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "control/model_engage.h"
#include "control/scripted_baseline.h"
#include "dds/endpoint.h"
#include "dds/error.h"
#include "dds/rig_convert.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "model_client/model_status.h"
#include "model_client/remote_predictor.h"
#include "optimizer/optimizer_core.h"
#include "util/cli.h"
#include "util/logging.h"
#include "util/ready.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

struct Options {
  std::string controller = "gp";
  control::StageMachineConfig stages;
  control::ModelEngageConfig engage;
  control::OptimizerConfig optimizer;
  control::ScriptedBaselineConfig baseline;
  optimizer::OptimizerCoreConfig core;
  std::string model_server;
  int predict_timeout_ms = 1000;
  bool start = false;
  uint32_t episode = 1;
  bool exit_after_episode = false;
  bool use_model_domain = true;
};

// ModelStatus from DDS (model_client::ModelStatusFeed: the reader, the
// conversion and the tracker), its domain into the capture optimizer.
class ModelDomainFeed {
 public:
  ModelDomainFeed(const dds::Participant& p, control::CaptureOptimizer& optimizer) : optimizer_(optimizer), feed_(p) {}
  bool applied() const { return feed_.tracker().applied(); }
  // Waits for a ModelStatus sample (bounded).
  void WaitForStatus(std::chrono::nanoseconds timeout) const { feed_.WaitForStatus(timeout); }
  void Update(const std::string& last_server) {
    for (const auto& id : feed_.Take()) {
      spdlog::warn("model server '{}' publishes no training range; the optimizer queries it unclamped", id);
    }
    auto& tracker = feed_.tracker();
    const auto d = tracker.Next(last_server);
    if (!d) return;
    optimizer_.set_domain(*d);
    spdlog::info("model domain {}: x_rb [{:.3f}, {:.3f}] z_rb [{:.3f}, {:.3f}] theta_r [{:.2f}, {:.2f}] "
                 "theta_b [{:.3f}, {:.3f}] lambda_r [{:.3f}, {:.3f}]",
                 tracker.applied_key(), d->min(0), d->max(0), d->min(1), d->max(1), d->min(2), d->max(2), d->min(3),
                 d->max(3), d->min(4), d->max(4));
  }

 private:
  control::CaptureOptimizer& optimizer_;
  model_client::ModelStatusFeed feed_;
};

int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int Run(Options& o, const util::CommonOptions& common) {
  dds::Participant p(common.domain, common.dds_config);
  model_client::RemotePredictorOptions ro;
  ro.server = o.model_server;
  ro.timeout = std::chrono::milliseconds(o.predict_timeout_ms);
  model_client::RemotePredictor model(p, ro);
  control::CaptureOptimizer capture(model, o.optimizer);
  std::unique_ptr<control::CaptureController> controller;
  if (o.controller == "gp") {
    controller = control::MakeModelController(capture, o.stages, o.engage);
    if (!model.WaitForServer(5s)) spdlog::warn("no model server matched yet; ENGAGE will stop until one answers");
  } else {
    controller = control::MakeScriptedBaseline(o.stages, o.baseline);
  }
  optimizer::OptimizerCore core(std::move(controller), o.core);
  std::optional<ModelDomainFeed> domain;
  if (o.controller == "gp" && o.use_model_domain) domain.emplace(p, capture);

  const std::string partition = dds::RigPartition(common.rig);
  dds::Reader<rockex_RockEstimate> estimates(p, partition, dds::profile::Status(8));
  dds::Reader<rockex_BucketState> buckets(p, partition, dds::profile::Sensor(512));
  dds::Reader<rockex_EpisodeEvent> episodes(p, partition, dds::profile::Status(4));
  dds::Writer<rockex_BucketCommand> commands(p, partition, dds::profile::Command());
  dds::Writer<rockex_ControllerState> states(p, partition, dds::profile::Status(16));
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(estimates.condition(), 1);
  ws.Attach(buckets.condition(), 2);
  ws.Attach(episodes.condition(), 3);
  ws.Attach(guard.get(), 4);
  spdlog::info("started: controller {}, r_S {} m, z weight {}, dL_max {} m, dtheta [{}, {}] rad, max steps {}, "
               "horizon {}, scoop lift above z_rb {} m to {} m, {}",
               o.controller, o.engage.capture_radius_m, o.optimizer.metric.z_weight, o.optimizer.bounds.dl_max_m,
               o.optimizer.bounds.dtheta_min_rad, o.optimizer.bounds.dtheta_max_rad, o.stages.max_steps, o.engage.lookahead.horizon,
               o.stages.scoop_lift_above_m, o.stages.scoop_lift_to_m,
               o.start ? "starting episode " + std::to_string(o.episode) : std::string("waiting for EpisodeEvent BEGIN"));

  // Ready once the rig's streams and the model are there (bounded; what is
  // missing is logged): the first episode's first ENGAGE step must not
  // depend on whether the model's domain had arrived yet.
  const auto wait_end = std::chrono::steady_clock::now() + 10s;
  auto left = [&] { return std::max<std::chrono::nanoseconds>(wait_end - std::chrono::steady_clock::now(), 0ns); };
  if (!buckets.WaitForWriters(1, left())) spdlog::warn("no BucketState writer (arm_driver) matched yet");
  if (!estimates.WaitForWriters(1, left())) spdlog::warn("no RockEstimate writer (estimator) matched yet");
  if (!commands.WaitForReaders(1, left())) spdlog::warn("no BucketCommand reader (arm_driver) matched yet");
  if (domain) {
    while (!domain->applied() && left() > 0ns && !dds::Shutdown::Requested()) {
      domain->WaitForStatus(left());
      domain->Update(model.last_server());
    }
    if (!domain->applied()) {
      spdlog::warn("no model domain (ModelStatus) yet; ENGAGE queries the model unclamped until one comes");
    }
  }
  util::AnnounceReady("optimizer");

  // A sample whose enum names no IDL value is refused, counted, logged once.
  uint64_t refused_samples = 0;
  auto checked = [&](const auto& sample) {
    std::string error;
    auto plain = dds::FromDds(sample, error);
    if (!plain && refused_samples++ == 0) spdlog::warn("refused a sample (logged once, counted): {}", error);
    return plain;
  };
  bool pending_start = o.start;
  bool was_active = false;
  while (!dds::Shutdown::Requested()) {
    ws.Wait(20ms);
    const int64_t now = MonotonicNs();
    for (auto& e : episodes.TakeValid()) {
      const auto ev = checked(*e);
      if (!ev) continue;
      const rig::EpisodeChange change = core.OnEpisodeEvent(*ev, now);
      if (ev->begin() || change != rig::EpisodeChange::kEnded) {
        spdlog::info("EpisodeEvent {} episode {}: {}", ev->begin() ? "BEGIN" : "END", ev->episode, rig::ToString(change));
      }
    }
    for (auto& b : buckets.TakeValid()) {
      if (const auto state = checked(*b)) core.OnBucketState(*state, now);
    }
    // --start: once an arm driver listens (a command to nobody is lost).
    if (pending_start && commands.MatchedReaders() > 0) {
      pending_start = false;
      core.StartEpisode(o.episode, now);
    }
    if (domain) domain->Update(model.last_server());
    for (auto& e : estimates.TakeValid()) {
      if (const auto estimate = checked(*e)) core.OnEstimate(*estimate, MonotonicNs());
    }
    core.Poll(MonotonicNs());
    for (auto& c : core.TakeCommands()) {
      c.source = "optimizer";
      dds::Owned<rockex_BucketCommand> m;
      dds::ToDds(c, *m);
      commands.Write(*m);
      spdlog::debug("command {} {} ({:.4f}, {:.4f}, {:.4f}) over {} s", c.command_id, rig::ToString(c.kind), c.dx_m,
                    c.dz_m, c.dtheta_rad, c.duration_s);
    }
    for (const auto& r : core.TakeReports()) {
      dds::Owned<rockex_ControllerState> m;
      dds::ToDds(r, *m);
      states.Write(*m);
      const bool bad = r.stage == control::Stage::kFailed || r.reason.find("stale") != std::string::npos;
      spdlog::log(bad ? spdlog::level::warn : spdlog::level::info,
                  "episode {} step {} {}: cmd {} r_R {:.4f} u (phi {:.3f}, dL {:.4f}, dtheta {:.3f}) J {:.3g} "
                  "round trips {}: {}",
                  r.episode, r.step, control::ToString(r.stage), r.command_id, r.r_r_m, r.phi_rad, r.dl_m,
                  r.dtheta_rad, r.cost, r.round_trips, r.reason);
    }
    if (was_active && !core.active()) {
      spdlog::info("episode {} ended in {}", core.episode(), control::ToString(core.stage()));
      if (o.exit_after_episode) break;
    }
    was_active = core.active();
  }
  spdlog::info("stopped ({} model round trips, {} samples refused)", model.round_trips(), refused_samples);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex optimizer: the capture controller, one bucket command per estimated step", "rockex-optimizer"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  auto& b = o.optimizer.bounds;
  app.add_option("--controller", o.controller, "gp (paper: argmin J) | scripted (baseline push)")
      ->check(CLI::IsMember({"gp", "scripted"}))
      ->capture_default_str();
  app.add_option("--r-s", o.engage.capture_radius_m, "capture radius r_S (m): SCOOP once r_R < r_S")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--z-weight", o.optimizer.metric.z_weight,
                 "capture metric: weight w of z_rb in J (eq. 21 with w Var dz + w (z_rb + E dz)^2) and in the capture "
                 "test sqrt(x_rb^2 + w z_rb^2) < r_S (1: the paper's Euclidean distance)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--lost-radius", o.engage.lost_radius_m, "FAILED once r_R exceeds this (m)")->capture_default_str();
  app.add_option("--max-steps", o.stages.max_steps, "control steps per episode before FAILED")->capture_default_str();
  app.add_option("--max-stale-steps", o.stages.max_stale_steps, "consecutive STOPs for stale inputs before FAILED")
      ->capture_default_str();
  app.add_option("--max-lost-steps", o.stages.max_lost_steps, "consecutive predict-only estimates before FAILED")
      ->capture_default_str();
  app.add_option("--dl-max", b.dl_max_m, "dL_max (m) per step")->check(util::Positive())->capture_default_str();
  app.add_option("--dl-min", b.dl_min_m, "dL_b lower bound (m) per step (paper: 0; > 0: the bucket always advances)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--phi-min", b.phi_min_rad, "direction of motion lower bound (rad; atan2(dz_b, dx_b))")
      ->capture_default_str();
  app.add_option("--phi-max", b.phi_max_rad, "direction of motion upper bound (rad)")->capture_default_str();
  app.add_option("--dtheta-min", b.dtheta_min_rad, "dtheta_b lower bound per step (rad)")->capture_default_str();
  app.add_option("--dtheta-max", b.dtheta_max_rad, "dtheta_b upper bound per step (rad)")->capture_default_str();
  auto& la = o.engage.lookahead;
  app.add_option("--horizon", la.horizon,
                 "ENGAGE look-ahead steps H: the first move of the H-step sequence of least expected summed "
                 "rock-to-bucket distance (1: the paper's one-step argmin J)")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  // Up to 16 x 18 x 7 = 2016 rows per look-ahead request, within a model
  // server's default --max-batch (4096).
  app.add_option("--lookahead-first-moves", la.first_moves, "H > 1: first moves compared (K)")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  app.add_option("--lookahead-directions", la.continuation_directions,
                 "H > 1: directions at dL_max among each later step's continuations")
      ->check(CLI::Range(1, 16))
      ->capture_default_str();
  app.add_option("--step-duration-s", o.engage.step_duration_s, "duration of one ENGAGE step (s)")->capture_default_str();
  app.add_option("--approach-offset-x", o.stages.approach.offset_x_m, "approach target x_rb (m)")->capture_default_str();
  app.add_option("--approach-offset-z", o.stages.approach.offset_z_m, "approach target z_rb (m)")->capture_default_str();
  app.add_option("--approach-duration-s", o.stages.approach.duration_s, "per approach move (s)")->capture_default_str();
  app.add_option("--push-distance", o.baseline.push_distance_m, "scripted: total push (m)")->capture_default_str();
  app.add_flag("!--scoop-as-written", o.stages.scoop_from_approach_attitude,
               "send the scoop's relative moves as written (default: the first also turns the bucket back to the "
               "approach angle, so the scoop ends at the same attitude whatever ENGAGE left)");
  app.add_option("--scoop-align-z", o.stages.scoop_align_z_gain,
                 "gain g: the scoop's first move also moves the bucket by g * z_rb (clamped to --scoop-align-z-max), "
                 "so the curl starts at the rock's height; 0: the paper's scoop")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--scoop-align-z-max", o.stages.scoop_align_z_max_m,
                 "bound of the --scoop-align-z move and of the --scoop-lift-above lift (m)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--scoop-lift-above", o.stages.scoop_lift_above_m,
                 "when the capture-time z_rb is above this (m), the scoop begins with a straight lift to "
                 "--scoop-lift-to (default: never, the paper's scoop)");
  app.add_option("--scoop-lift-to", o.stages.scoop_lift_to_m, "z_rb the --scoop-lift-above lift leaves (m)")
      ->capture_default_str();
  app.add_option("--scoop-lift-advance", o.stages.scoop_lift_advance_m,
                 "after a --scoop-lift-above lift, the first scoop move advances this much (m; 0: curl in place; "
                 "default: as written)");
  app.add_option("--max-estimate-age-s", o.core.max_estimate_age_s, "older estimates (rig clock) are stale")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--max-bucket-silence-s", o.core.max_bucket_silence_s, "bucket state stale after this (wall s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--step-timeout-s", o.core.step_timeout_s,
                 "STOP when no estimate comes this long after the step completed (wall s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--model-server", o.model_server, "model server id (default: any live one, with failover)");
  app.add_option("--predict-timeout-ms", o.predict_timeout_ms, "per model round trip")
      ->check(CLI::Range(1, 60000))
      ->capture_default_str();
  app.add_flag("--start", o.start, "start an episode now instead of waiting for EpisodeEvent BEGIN");
  app.add_option("--episode", o.episode, "episode number for --start")->capture_default_str();
  app.add_flag("--exit-after-episode", o.exit_after_episode, "exit when the episode ends");
  app.add_flag("!--ignore-model-domain", o.use_model_domain,
               "query the model at the raw estimate, not clamped to its training range (ModelStatus)");
  std::vector<std::string> scoop_then;
  app.add_option("--scoop-then", scoop_then,
                 "DX,DZ,DTHETA,SECONDS (or DX:DZ:DTHETA:SECONDS): one more relative move after the scoop's "
                 "(repeat for several), e.g. 0,0,0.3,2 curls the bucket 0.3 rad further");
  if (auto code = util::Parse(app, argc, argv)) return *code;
  for (const auto& spec : scoop_then) {
    std::vector<double> v;
    std::string list = spec;
    std::replace(list.begin(), list.end(), ':', ',');  // ':' too: a --variant definition splits on ','
    std::stringstream ss(list);
    for (std::string item; std::getline(ss, item, ',');) {
      try {
        std::size_t used = 0;
        v.push_back(std::stod(item, &used));
        if (used != item.size()) v.push_back(NAN);
      } catch (const std::exception&) {
        v.push_back(NAN);
      }
    }
    if (v.size() != 4 || !std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); }) || !(v[3] > 0)) {
      std::fprintf(stderr, "rockex-optimizer: error: --scoop-then '%s': four finite numbers DX,DZ,DTHETA,SECONDS "
                   "(SECONDS > 0)\n", spec.c_str());
      return util::kUsageError;
    }
    o.stages.scoop_moves.push_back({control::MoveKind::kRelative, v[0], v[1], v[2], v[3]});
  }
  o.baseline.push_step_m = b.dl_max_m;
  o.baseline.step_duration_s = o.engage.step_duration_s;
  util::SetupLogging("optimizer", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return util::ExitCodeFor(e);
  }
}
