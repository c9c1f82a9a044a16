#include "cli/campaign_runner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "cli/rig_session.h"
#include "cli/rig_stack.h"
#include "dds/endpoint.h"
#include "dds/json.h"
#include "dds/rpc_client.h"
#include "dds/waitset.h"

namespace rockex::cli {
namespace {
using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The campaign's view of the rig: readers deep enough that a campaign
// process stalled by a busy machine loses nothing of a trial (a sample
// pushed out of a keep-last history would change its record).
// The rig itself (resets, episodes, quiescing) through a RigSession.
struct RigLink {
  explicit RigLink(dds::Participant& p, const std::string& rig)
      : session(p, rig, SessionOptions()),
        controller(p, dds::RigPartition(rig), dds::profile::Status(4096)),
        truth(p, dds::RigPartition(rig), dds::profile::Sensor(8192)),
        estimate(p, dds::RigPartition(rig), dds::profile::Status(4096)) {}
  static RigSessionOptions SessionOptions() {
    RigSessionOptions o;
    o.source = "campaign";
    // The campaign's own commands (quiesce STOPs) in a range of their own,
    // so that their ids never collide with the optimizer's in the estimator.
    o.first_command_id = uint64_t{1} << 40;
    o.event_history = 4;
    // As `operator` (DDS Security) the campaign may not command the arm:
    // it quiesces by END and waiting for rest (rig_session.h).
    o.commands = CommandAccess::kIfPermitted;
    return o;
  }
  RigSession session;
  dds::Reader<rockex_ControllerState> controller;
  dds::Reader<rockex_GroundTruth> truth;
  dds::Reader<rockex_RockEstimate> estimate;
};

// TrialResult::aborted of a trial cut short by SIGINT/SIGTERM.
constexpr const char* kInterrupted = "interrupted";

// One trial: reset to the scenario, wait for the controller's last decision
// and then for what its record needs (campaign::TrialRecord: all by rig
// stamps), or give up at the timeout. `dead` names a service that died
// (checked every 200 ms): the trial is then aborted, not judged.
TrialResult RunTrial(const campaign::TrialScenario& sc, uint32_t episode, double timeout_s, RigLink& rig,
                     const std::function<std::string()>& dead) {
  TrialResult r;
  r.scenario = sc;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  // Drop what earlier trials left behind.
  rig.controller.Take(4096);
  rig.truth.Take(8192);
  rig.estimate.Take(4096);

  auto rep = rig.session.Reset({episode, sc.soil, sc.rock_id, sc.seed, sc.rock_x_m}, 120s);
  if (!rep.ok()) {
    r.aborted = dead();
    r.reason = "reset failed: " + rep.error;
    r.verdict = {false, r.reason};
    r.reset_failed = r.aborted.empty();
    return r;
  }
  r.rock_length_m = rep.reply->rock_length_m;

  campaign::TrialRecord record(episode);
  auto drain = [&] {
    for (auto& s : rig.controller.TakeValid(4096)) record.OnDecision(*s);
    for (auto& e : rig.estimate.TakeValid(4096)) record.OnEstimate(*e);
    for (auto& g : rig.truth.TakeValid(8192)) record.OnTruth(*g);
  };
  // The controller's last decision, then (bounded) the truth and estimate it needs.
  double complete_by_s = std::numeric_limits<double>::infinity();
  while (!record.complete()) {
    if (elapsed_s() > timeout_s) {
      r.reason = "trial timed out";
      break;
    }
    if (record.finished() && !std::isfinite(complete_by_s)) complete_by_s = elapsed_s() + 10.0;
    if (elapsed_s() > complete_by_s) {
      record.GiveUp();
      break;
    }
    if (r.aborted = dead(); !r.aborted.empty()) break;
    if (dds::Shutdown::Requested()) {  // SIGINT/SIGTERM: not judged, not counted
      r.aborted = kInterrupted;
      break;
    }
    rig.controller.WaitForData(200ms);
    drain();
  }
  drain();
  r.counters = record.counters();
  r.model_versions = record.model_versions();
  r.trajectory = record.Trajectory();
  r.length_estimate_m = record.length_estimate_m();
  if (r.aborted == kInterrupted) {
    r.reason = "aborted: interrupted (SIGINT or SIGTERM)";
    r.verdict = {false, r.reason};
  } else if (!r.aborted.empty()) {
    r.reason = "aborted: " + r.aborted + " died during the trial";
    r.verdict = {false, r.reason};
  } else if (record.finished()) {
    const auto& d = record.final_decision();
    r.steps = static_cast<int>(d.step);
    r.r_r_m = d.r_r_m;
    r.final_stage = dds::ToString(d.stage);
    r.reason = d.reason;
    const auto truth = record.final_truth();
    if (truth) {
      r.rock_in_bucket = truth->rock_in_bucket;
      r.clearance_m = truth->rock_clearance_m;
    }
    r.verdict = truth ? campaign::Judge(record.done(), r.rock_in_bucket, r.clearance_m)
                      : campaign::Verdict{false, "no ground truth"};
  } else {
    r.verdict = campaign::Judge(false, false, 0.0);
  }

  rig.session.EndEpisode({episode, 0, sc.soil, sc.rock_id, r.rock_length_m, sc.seed},
                         !r.aborted.empty() ? "aborted" : (r.verdict.success ? "success" : "failure"));
  r.wall_s = elapsed_s();
  return r;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

constexpr const char* kTrialsHeader =
    "trial,condition,controller,rock_id,rock_length_m,seed,rock_x_m,final_stage,steps,r_r_m,length_estimate_m,"
    "rock_in_bucket,rock_clearance_m,success,aborted,reason,counters,wall_s,rig,model_version\n";
constexpr const char* kTrajectoryHeader =
    "trial,rock_id,rock_length_m,t_s,stage,bucket_x_m,bucket_z_m,bucket_theta_rad,rock_x_m,rock_z_m,"
    "rock_theta_rad,rock_in_bucket,rock_clearance_m\n";

void WriteTrialRow(std::ostream& csv, std::ostream& traj, const std::string& condition, const std::string& controller,
                   const TrialResult& r) {
  const auto& sc = r.scenario;
  const int k = sc.trial;
  csv << k << "," << condition << "," << controller << "," << sc.rock_id << "," << Num(r.rock_length_m) << ","
      << sc.seed << "," << Num(sc.rock_x_m) << "," << r.final_stage << "," << r.steps << "," << Num(r.r_r_m) << ","
      << Num(r.length_estimate_m) << "," << (r.rock_in_bucket ? 1 : 0) << "," << Num(r.clearance_m) << ","
      << (r.verdict.success ? 1 : 0) << "," << (r.aborted.empty() ? "" : r.aborted) << ",\"" << r.verdict.reason
      << (r.reason.empty() || r.reason == r.verdict.reason ? "" : "; " + r.reason) << "\"," << r.counters.ToString()
      << "," << Num(r.wall_s) << "," << r.rig << "," << r.model_versions << "\n";
  for (const auto& pt : r.trajectory) {
    const auto& g = pt.truth;
    traj << k << "," << sc.rock_id << "," << Num(r.rock_length_m) << "," << Num(pt.t_s) << ","
         << dds::ToString(pt.stage) << "," << Num(g.bucket_x_m) << "," << Num(g.bucket_z_m) << ","
         << Num(g.bucket_theta_rad) << "," << Num(g.rock_x_m) << "," << Num(g.rock_z_m) << ","
         << Num(g.rock_theta_rad) << "," << (g.rock_in_bucket ? 1 : 0) << "," << Num(g.rock_clearance_m) << "\n";
  }
}

// One rig of a campaign: its services (none with no_spawn), the campaign's
// link to it, and the episode to end before its next trial.
struct CampaignRig {
  std::string name;
  std::unique_ptr<RigStack> stack;
  std::unique_ptr<RigLink> link;
  uint32_t last_episode = 0;  // 0: the simulator's start-up scenario
  fs::path record_dir;
};

}  // namespace

struct CampaignRunner::Impl {
  // Declared first: the rigs' links' readers go before it.
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<RigStack> compute;  // the model server, shared by every rig
  std::vector<CampaignRig> rigs;
  std::mutex mu;                      // the compute stack, and what the rig workers share in Run
  std::string model_server_id;
  uint32_t episodes_used = 0;  // episode numbers of earlier runs: each run numbers its trials after them
};

CampaignRunner::CampaignRunner(CampaignConfig config, const util::CommonOptions& common)
    : config_(std::move(config)), impl_(std::make_unique<Impl>()) {
  const CampaignConfig& o = config_;
  if (o.parallel > 1 && o.no_spawn) throw std::invalid_argument("parallel rigs are started here: not with no_spawn");
  const fs::path log_root = o.log_root.empty() ? fs::temp_directory_path() / "rockex-logs" : fs::path(o.log_root);
  impl_->participant = std::make_unique<dds::Participant>(common.domain, common.dds_config);
  impl_->rigs.resize(static_cast<std::size_t>(std::max(1, o.parallel)));
  const int rig_count = static_cast<int>(impl_->rigs.size());
  for (int i = 0; i < rig_count; ++i) {
    auto& rig = impl_->rigs[static_cast<std::size_t>(i)];
    rig.name = rig_count == 1 ? common.rig : common.rig + "-" + std::to_string(i + 1);
    if (o.record) {
      rig.record_dir = rig_count == 1 ? fs::path(o.record_root) : fs::path(o.record_root) / rig.name;
    }
  }
  impl_->model_server_id = "model-" + common.rig;
  if (!o.no_spawn) {
    RigStackOptions base;
    base.domain = common.domain;
    base.dds_config = common.dds_config;
    base.controller = o.controller;
    base.small_pit = o.small_pit;
    base.cache_dir = o.cache_dir;
    // "Just behind the rock" (Fig. 3a) for this bucket: its cutting edge is
    // 0.16 m ahead of the capture point, so the capture point stops about
    // 0.16 + lambda/2 + a margin behind the rock's centre.
    base.optimizer_args = {"--approach-offset-x", std::to_string(o.approach_offset_x_m), "--r-s",
                           std::to_string(o.capture_radius_m)};
    // The scripted baseline (the paper's Fig. 1 heuristic) pushes straight
    // ahead until the rock, if it did not move, would be 0.03 m from the
    // capture point: as deep into the bucket as the soil lets it, then scoops.
    base.optimizer_args.push_back("--push-distance");
    base.optimizer_args.push_back(std::to_string(o.approach_offset_x_m - 0.03));
    base.optimizer_args.insert(base.optimizer_args.end(), o.optimizer_args.begin(), o.optimizer_args.end());

    RigStackOptions co = base;
    co.rig = common.rig;
    co.rig_services = false;
    co.log_dir = log_root.string();
    co.model_path = fs::absolute(o.model).string();
    co.model_server_id = impl_->model_server_id;
    impl_->compute = std::make_unique<RigStack>(co);
    std::printf("starting the model server and %d rig stack%s (logs in %s)\n", rig_count, rig_count == 1 ? "" : "s",
                log_root.c_str());
    std::fflush(stdout);
    impl_->compute->Start();
    for (auto& rig : impl_->rigs) {
      RigStackOptions so = base;
      so.rig = rig.name;
      so.spawn_model_server = false;
      so.log_dir = (rig_count == 1 ? log_root : log_root / rig.name).string();
      so.recorder = o.record;
      so.record_dir = rig.record_dir.string();
      rig.stack = std::make_unique<RigStack>(so);
      rig.stack->Start();
    }
  }
  for (auto& rig : impl_->rigs) {
    rig.link = std::make_unique<RigLink>(*impl_->participant, rig.name);
    if (!rig.link->session.WaitForResetServer(60s)) {
      throw std::runtime_error("no rig_sim answers resets on " + dds::RigPartition(rig.name));
    }
  }
}

CampaignRunner::~CampaignRunner() {
  // Rigs first (their recorders last within each), then the model server.
  for (auto& rig : impl_->rigs) rig.link.reset();
  for (auto& rig : impl_->rigs) rig.stack.reset();
  impl_->compute.reset();
}

std::vector<std::string> CampaignRunner::rig_names() const {
  std::vector<std::string> out;
  for (const auto& rig : impl_->rigs) out.push_back(rig.name);
  return out;
}

std::vector<fs::path> CampaignRunner::record_dirs() const {
  std::vector<fs::path> out;
  for (const auto& rig : impl_->rigs) {
    if (!rig.record_dir.empty()) out.push_back(rig.record_dir);
  }
  return out;
}

RunSummary CampaignRunner::Run(campaign::Condition condition, int trials, uint64_t seed, const fs::path& out) {
  const CampaignConfig& o = config_;
  const std::string condition_name = campaign::ToString(condition);
  auto& mu = impl_->mu;
  const int rig_count = static_cast<int>(impl_->rigs.size());
  fs::create_directories(out);
  std::ofstream csv(out / "trials.csv");
  csv << kTrialsHeader;
  std::ofstream traj(out / "trajectories.csv");
  traj << kTrajectoryHeader;
  std::vector<std::optional<TrialResult>> finished(static_cast<std::size_t>(trials));
  RunSummary sum;
  // Trial k is episode episode_base + k + 1 on whichever rig runs it: one
  // number per trial across runs, so no service takes a later run's BEGIN
  // for an episode it has already seen (the scene itself does not depend on
  // the number: rig_sim seeds the mocap noise with the scenario's seed).
  const uint32_t episode_base = impl_->episodes_used;
  impl_->episodes_used += static_cast<uint32_t>(trials);
  int next_trial = 0, done_trials = 0;
  bool stop = false;

  // A service of `rig` (or the shared model server) that exited; with
  // no_spawn nothing is watched.
  auto dead = [&](CampaignRig& rig) -> std::string {
    if (impl_->compute) {
      std::lock_guard lock(mu);
      if (std::string who = impl_->compute->Dead(); !who.empty()) return who;
    }
    return rig.stack ? rig.stack->Dead() : std::string();
  };
  // A dead service is restarted before the rig's next trial (or, with
  // stop_on_fault, ends the run).
  auto recover = [&](CampaignRig& rig, const std::string& who, int trial) -> bool {
    {
      std::lock_guard lock(mu);
      // On the progress stream: the operator sees it between the trial lines.
      std::printf("%s%s died during trial %d (see its log)%s\n", who.c_str(),
                  rig_count > 1 && who != "model_server" ? (" of " + rig.name).c_str() : "", trial + 1,
                  o.stop_on_fault ? "; stopping (--stop-on-fault)" : "; restarting it");
      std::fflush(stdout);
    }
    if (o.stop_on_fault || !rig.stack) return false;
    try {
      if (who == "model_server") {
        std::lock_guard lock(mu);
        if (!impl_->compute->Dead().empty()) impl_->compute->Restart(who);  // another rig may have already
      } else {
        rig.stack->Restart(who);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rockex campaign: error: restarting %s: %s\n", who.c_str(), e.what());
      return false;
    }
    return true;
  };
  auto fail = [&] {
    std::lock_guard lock(mu);
    stop = true;
    sum.exit_code = 1;
  };

  // Each rig takes the next trial as soon as it is free. A trial is a
  // function of the campaign seed and its index alone (the reset rebuilds
  // the world, the simulated mocap counts from the reset, every service
  // starts a new episode at its BEGIN), so which rig runs it, and after
  // which trial, does not change its verdict.
  auto worker = [&](CampaignRig& rig) {
    int previous = -1;
    for (;;) {
      int k = 0;
      {
        std::lock_guard lock(mu);
        if (stop || next_trial >= trials || dds::Shutdown::Requested()) return;
        k = next_trial++;
      }
      // The simulator's default placement: 0.60 m in the full pit, 0.45 m in the small one.
      const double nominal_x = std::isfinite(o.rock_x_m) ? o.rock_x_m : (o.small_pit ? 0.45 : 0.60);
      const auto sc = campaign::MakeTrial(condition, k, seed, nominal_x);
      if (const std::string who = dead(rig); !who.empty() && !recover(rig, who, previous)) return fail();
      std::string why;
      // The rig's last episode ends before this trial begins.
      if (!rig.link->session.Quiesce(rig.last_episode, why)) {
        std::fprintf(stderr, "rockex campaign: error: %s before trial %d: %s\n", rig.name.c_str(), k + 1, why.c_str());
        return fail();
      }
      const auto episode = static_cast<uint32_t>(episode_base + k + 1);
      TrialResult r = RunTrial(sc, episode, o.trial_timeout_s, *rig.link, [&] { return dead(rig); });
      r.rig = rig.name;
      rig.last_episode = episode;
      previous = k;
      if (r.reset_failed) {
        std::fprintf(stderr, "rockex campaign: error: trial %d: %s\n", k + 1, r.reason.c_str());
        return fail();
      }
      const std::string aborted = r.aborted;
      {
        std::lock_guard lock(mu);
        if (!r.aborted.empty()) {
          ++sum.aborted;
          sum.aborted_services.push_back(r.aborted);
        } else {
          ++sum.ran;
          if (r.verdict.success) ++sum.successes;
        }
        if (r.counters.Anomalous()) ++sum.anomalous;
        ++done_trials;
        WriteTrialRow(csv, traj, condition_name, o.controller, r);  // in finishing order; sorted at the end
        csv.flush();
        traj.flush();
        std::printf("trial %d/%d  %-12s %-9s %-12s steps %3d  r_R %s m  lambda_hat %s m  %s (%s)  %.0f s  [%d/%d]%s%s\n",
                    k + 1, trials, sc.rock_id.c_str(), sc.soil.c_str(), r.final_stage.c_str(), r.steps,
                    Num(r.r_r_m).c_str(), Num(r.length_estimate_m).c_str(),
                    !r.aborted.empty() ? "ABORTED" : (r.verdict.success ? "SUCCESS" : "failure"),
                    r.verdict.reason.c_str(), r.wall_s, sum.successes, sum.ran,
                    rig_count > 1 ? ("  " + rig.name + ", " + std::to_string(done_trials) + " done").c_str() : "",
                    r.counters.Anomalous() ? ("  [" + r.counters.ToString() + "]").c_str() : "");
        std::fflush(stdout);
        finished[static_cast<std::size_t>(k)] = std::move(r);
      }
      if (aborted == kInterrupted) return;
      if (!aborted.empty() && !recover(rig, aborted, k)) return fail();
    }
  };
  if (rig_count == 1) {
    worker(impl_->rigs[0]);
  } else {
    std::vector<std::thread> threads;
    for (auto& rig : impl_->rigs) threads.emplace_back(worker, std::ref(rig));
    for (auto& t : threads) t.join();
  }
  // In trial order, so that a parallel campaign writes what a sequential one does.
  csv.close();
  traj.close();
  std::ofstream sorted_csv(out / "trials.csv");
  std::ofstream sorted_traj(out / "trajectories.csv");
  sorted_csv << kTrialsHeader;
  sorted_traj << kTrajectoryHeader;
  for (auto& f : finished) {
    if (!f) continue;
    WriteTrialRow(sorted_csv, sorted_traj, condition_name, o.controller, *f);
    sum.trials.push_back(std::move(*f));
  }
  return sum;
}

bool CampaignRunner::SwapModel(const std::string& model_path, uint32_t& version, std::string& why) {
  dds::RpcClient<rockex_ModelReloadRequest, rockex_ModelReloadReply> client(*impl_->participant, dds::kModelPartition);
  if (!client.WaitForServer(30s)) {
    why = "no model server answers reload requests";
    return false;
  }
  dds::Owned<rockex_ModelReloadRequest> rq;
  dds::CopyString(rq->target_server, impl_->model_server_id);
  dds::CopyString(rq->model_path, fs::absolute(model_path).string());
  const auto rep = client.Call(*rq, 300s);
  if (!rep.ok()) {
    why = "reload request: " + rep.error;
    return false;
  }
  if (rep.reply->status != rockex_RPC_OK) {
    why = std::string(rep.reply->error, strnlen(rep.reply->error, sizeof rep.reply->error));
    return false;
  }
  version = rep.reply->model_version;
  const std::string model_id(rep.reply->model_id, strnlen(rep.reply->model_id, sizeof rep.reply->model_id));
  // The rigs' clients follow ModelStatus (the estimator and optimizer take
  // the model's domain from it): wait until it names the new model.
  dds::Reader<rockex_ModelStatus> status(*impl_->participant, dds::kModelPartition, dds::profile::Status(16));
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (std::chrono::steady_clock::now() < deadline) {
    status.WaitForData(200ms);
    for (auto& s : status.TakeValid(16)) {
      if (std::string(s->model_id, strnlen(s->model_id, sizeof s->model_id)) == model_id &&
          s->model_version == version) {
        return true;
      }
    }
  }
  why = "the model server took " + model_id + " but its ModelStatus did not say so within 30 s";
  return false;
}

}  // namespace rockex::cli
