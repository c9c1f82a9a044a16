// rockex-estimator: the GP-UKF rock estimator as a DDS service. RockPose,
// BucketState, BucketCommand and EpisodeEvent of one rig in; RockEstimate
// out (transient-local), one per completed control step. The logic is
// EstimatorCore; this file only wires DDS and the clock to it.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "dds/endpoint.h"
#include "dds/error.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "dds/rig_convert.h"
#include "estimator/estimator_core.h"
#include "estimator/filter_options.h"
#include "gp/model_file.h"
#include "model_client/model_status.h"
#include "model_client/remote_predictor.h"
#include "util/cli.h"
#include "util/logging.h"
#include "util/ready.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

struct Options {
  estimator::EstimatorConfig config;
  std::string model_server;  // "" any
  int predict_timeout_ms = 1000;
  std::string local_model;   // in-process GP instead of the model server
  double wait_for_server_s = 10.0;
};

int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void LogDomain(const estimator::EstimatorCore& core, const std::string& source) {
  spdlog::info("model domain {}: lambda_r [{:.4f}, {:.4f}] m, longest trained step {:.4f} m (steps up to {:.4f} m "
               "through the GP)",
               source, core.domain()->min_length_m, core.domain()->max_length_m, core.domain()->max_dl_m,
               core.max_step_through_model_m());
}

int Run(const Options& o, const util::CommonOptions& common) {
  dds::Participant p(common.domain, common.dds_config);
  std::unique_ptr<gp::BatchPredictor> predictor;
  std::function<estimator::ModelIdentity()> identity;
  model_client::RemotePredictor* remote = nullptr;
  std::unique_ptr<gp::LoadedModel> local;
  if (!o.local_model.empty()) {
    local = std::make_unique<gp::LoadedModel>(gp::LoadModelFile(o.local_model));
    const std::string id = "local:" + local->file_hash;
    identity = [id] { return estimator::ModelIdentity{id, 0}; };
    spdlog::info("local model {} (N={})", local->file_hash, local->model->training_size());
  } else {
    model_client::RemotePredictorOptions ro;
    ro.server = o.model_server;
    ro.timeout = std::chrono::milliseconds(o.predict_timeout_ms);
    auto rp = std::make_unique<model_client::RemotePredictor>(p, ro);
    remote = rp.get();
    if (!rp->WaitForServer(std::chrono::duration_cast<std::chrono::nanoseconds>(
            std::chrono::duration<double>(o.wait_for_server_s)))) {
      spdlog::warn("no model server matched within {} s; estimates will be stale until one answers",
                   o.wait_for_server_s);
    }
    identity = [remote] { return estimator::ModelIdentity{remote->last_server(), remote->last_model_version()}; };
    predictor = std::move(rp);
  }
  gp::BatchPredictor& model = local ? static_cast<gp::BatchPredictor&>(*local->model) : *predictor;
  estimator::EstimatorConfig config = o.config;
  if (local) estimator::SetModelFileDomain(config, *local);  // a remote model's comes with its ModelStatus
  estimator::EstimatorCore core(model, config, identity);
  if (local) LogDomain(core, "local:" + local->file_hash);

  // The domain of the model the predictor uses (the server it asked last),
  // again whenever that server swaps models or another one answers.
  std::optional<model_client::ModelStatusFeed> status;
  if (remote) status.emplace(p);
  auto follow_domain = [&] {
    if (!status) return;
    for (const std::string& id : status->Take()) {
      spdlog::warn("model server '{}' publishes no training range: the estimator cannot use its domain", id);
    }
    const auto s = status->tracker().NextStatus(remote->last_server());
    if (!s) return;
    std::string error;
    const auto d = estimator::ModelDomainOf(s->input_min, s->input_max, error);
    if (!d || !core.SetModelDomain(*d, error)) {
      spdlog::error("model domain of {}/{} refused: {}; {}", s->server_id, s->model_id, error,
                    core.domain() ? "the last one stays" : "no estimate initialises until a usable one comes");
      return;
    }
    LogDomain(core, s->server_id + "/" + s->model_id);
  };

  const std::string partition = dds::RigPartition(common.rig);
  dds::Reader<rockex_RockPose> poses(p, partition, dds::profile::Sensor(256));
  dds::Reader<rockex_BucketState> buckets(p, partition, dds::profile::Sensor(512));
  dds::Reader<rockex_BucketCommand> commands(p, partition, dds::profile::Command());
  dds::Reader<rockex_EpisodeEvent> episodes(p, partition, dds::profile::Status(4));
  dds::Writer<rockex_RockEstimate> estimates(p, partition, dds::profile::Status(4));
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(poses.condition(), 1);
  ws.Attach(buckets.condition(), 2);
  ws.Attach(commands.condition(), 3);
  ws.Attach(episodes.condition(), 4);
  ws.Attach(guard.get(), 5);
  if (status) ws.Attach(status->condition(), 6);
  spdlog::info("started: model {}, pose tolerance {} s, pose wait {} s, lambda0 {} m (var {} m^2), R ({}, {}, {}), "
               "process-noise scale {}",
               local ? "local" : (o.model_server.empty() ? "any server" : o.model_server),
               o.config.pose_tolerance_s, o.config.pose_wait_s, o.config.initial_length_m,
               o.config.initial_length_variance, o.config.ukf.measurement_variance(0),
               o.config.ukf.measurement_variance(1), o.config.ukf.measurement_variance(2),
               o.config.ukf.transition.variance_scale);

  // Ready once the rig's streams are matched (bounded: a missing writer is
  // logged, and the estimator runs anyway).
  const auto match_wait = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(o.wait_for_server_s));
  if (!poses.WaitForWriters(1, match_wait)) spdlog::warn("no RockPose writer (mocap_bridge) matched yet");
  if (!buckets.WaitForWriters(1, match_wait)) spdlog::warn("no BucketState writer (arm_driver) matched yet");
  if (!episodes.WaitForWriters(1, match_wait)) spdlog::warn("no EpisodeEvent writer (rig_sim) matched yet");
  // And once the model's domain is known (bounded): the first episode must
  // not depend on whether a ModelStatus had arrived yet.
  if (status) {
    const auto domain_end = std::chrono::steady_clock::now() + match_wait;
    while (!core.domain() && !dds::Shutdown::Requested()) {
      const auto left = domain_end - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) break;
      status->WaitForStatus(std::chrono::duration_cast<std::chrono::nanoseconds>(left));
      follow_domain();
    }
    if (!core.domain()) {
      spdlog::warn("no model domain (ModelStatus) yet: estimates are stale 'not initialised' until one comes");
    }
  }
  util::AnnounceReady("estimator");

  uint64_t published = 0;
  uint64_t rejected = 0;
  // A sample whose enum names no IDL value is refused, counted, logged once.
  uint64_t refused_samples = 0;
  auto checked = [&](const auto& sample) {
    std::string error;
    auto plain = dds::FromDds(sample, error);
    if (!plain && refused_samples++ == 0) spdlog::warn("refused a sample (logged once, counted): {}", error);
    return plain;
  };
  while (!dds::Shutdown::Requested()) {
    ws.Wait(core.step_pending() ? 5ms : 50ms);
    follow_domain();
    // Commands before states, so a step's command is known at its completion.
    for (auto& c : commands.TakeValid()) {
      if (const auto command = checked(*c)) core.OnCommand(*command, MonotonicNs());
    }
    for (auto& e : episodes.TakeValid()) {
      const auto ev = checked(*e);
      if (!ev) continue;
      const rig::EpisodeChange change = core.OnEpisodeEvent(*ev, MonotonicNs());
      if (change == rig::EpisodeChange::kBegun) {
        spdlog::info("episode {} begins: estimator re-initialises", ev->episode);
      } else if (change == rig::EpisodeChange::kLateBegin) {
        spdlog::info("BEGIN of episode {} after its END: ignored", ev->episode);
      }
    }
    for (auto& r : poses.TakeValid(256)) core.OnRockPose(dds::FromDds(*r), MonotonicNs());
    for (auto& b : buckets.TakeValid()) {
      if (const auto state = checked(*b)) core.OnBucketState(*state, MonotonicNs());
    }
    core.Poll(MonotonicNs());
    if (core.rejected_samples() != rejected) {
      spdlog::warn("{} rig sample(s) with a non-finite number ignored ({} so far)", core.rejected_samples() - rejected,
                   core.rejected_samples());
      rejected = core.rejected_samples();
    }
    for (const rig::RockEstimate& e : core.TakeEstimates()) {
      dds::Owned<rockex_RockEstimate> m;
      dds::ToDds(e, *m);
      try {
        estimates.Write(*m);
        ++published;
      } catch (const std::exception& ex) {
        spdlog::error("RockEstimate write failed: {}", ex.what());
      }
      const auto level = e.stale ? spdlog::level::warn : spdlog::level::info;
      spdlog::log(level, "step {} cmd {}: x_rb {:.4f} z_rb {:.4f} theta_r {:.3f} lambda_r {:.4f} (sd {:.4f}){}{}{}{}",
                  e.step, e.command_id, e.mean(0), e.mean(1), e.mean(2), e.mean(4),
                  std::sqrt(std::max(0.0, e.covariance(4, 4))), e.updated ? "" : " [predict only]",
                  e.stale ? " [STALE]" : "", e.reason.empty() ? "" : ": ", e.reason);
    }
  }
  // (deploy tests parse "stopped after N estimates (K model round trips)".)
  spdlog::info("stopped after {} estimates{}, {} samples refused", published,
               remote ? fmt::format(" ({} model round trips)", remote->round_trips()) : std::string(), refused_samples);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex estimator: GP-UKF rock pose and length estimate per control step", "rockex-estimator"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  auto& c = o.config;
  app.add_option("--model-server", o.model_server, "model server id to use (default: any live one, with failover)");
  app.add_option("--predict-timeout-ms", o.predict_timeout_ms, "per model round trip")
      ->check(CLI::Range(1, 60000))
      ->capture_default_str();
  app.add_option("--local-model", o.local_model, "predict in-process with this model file instead of a model server")
      ->check(CLI::ExistingFile);
  app.add_option("--wait-for-server-s", o.wait_for_server_s, "wait this long for a model server at start")
      ->capture_default_str();
  estimator::AddFilterOptions(app, c);
  app.add_option("--pose-wait-s", c.pose_wait_s, "wait this long (wall) for the step-end pose, then predict only")
      ->check(util::NonNegative())
      ->capture_default_str();
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("estimator", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return util::ExitCodeFor(e);
  }
}
