// rockex-cli-requires: rockex_dds rockex_campaign
// `rockex campaign`: the paper's Table II on the simulator. Each trial resets
// the rig to a seeded scenario and runs the full stack of services as
// separate processes until the controller finishes; the verdict comes from
// ground truth. Writes trials.csv and summary.json, a progress line per trial.
// --parallel K runs K such rigs at once against one model server.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "campaign/plan.h"
#include "campaign/trial_record.h"
#include "cli/command.h"
#include "cli/plot_script.h"
#include "cli/rig_stack.h"
#include "dds/endpoint.h"
#include "dds/json.h"
#include "dds/rpc.h"
#include "dds/waitset.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

struct CampaignOptions {
  std::string condition = "train-rocks-flat";
  int trials = 20;
  std::string model;
  std::string out = "runs/campaign";
  std::string controller = "gp";
  uint64_t seed = 1;
  double trial_timeout_s = 600;
  bool small_pit = false;
  bool record = false;
  std::string cache_dir;
  bool no_spawn = false;  // the stack is already running (e.g. on network namespaces)
  double rock_x_m = std::numeric_limits<double>::quiet_NaN();  // nominal; NaN: the pit's default
  double approach_offset_x_m = 0.25;
  // r_S: the rock counts as "in" the bucket (Fig. 3c) once its centre is this
  // close to the capture point (the paper gives no value). For the
  // simulator's bucket the cutting edge is 0.16 m ahead of the capture point.
  // The scripted scoop captures rocks whose centre is 0.09-0.16 m from the
  // capture point when it starts (the baseline's own successful scoops, full
  // demo), and a rock pushed through soil rarely gets closer than ~0.1 m: the
  // soil it pushes ahead of it moves it on as fast as the bucket closes (with
  // r_S = 0.07 the GP controller stalled at r_R 0.09-0.12 m in 8 of 10 demo
  // trials until the step limit). 0.13 m: inside the range the scoop takes.
  double capture_radius_m = 0.13;
  std::vector<std::string> optimizer_args;  // passed through to rockex-optimizer
  bool stop_on_fault = false;  // a dead service ends the campaign instead of aborting one trial
  int parallel = 1;            // rigs at once, one model server for all
};

struct TrialResult {
  campaign::TrialScenario scenario;
  std::string final_stage = "none";
  int steps = 0;
  double r_r_m = std::numeric_limits<double>::quiet_NaN();
  double length_estimate_m = std::numeric_limits<double>::quiet_NaN();
  double rock_length_m = std::numeric_limits<double>::quiet_NaN();
  bool rock_in_bucket = false;
  double clearance_m = std::numeric_limits<double>::quiet_NaN();
  campaign::Verdict verdict;
  double wall_s = 0;
  std::string reason;
  bool reset_failed = false;  // the trial never started: a setup problem, not a capture failure
  std::string aborted;        // the service that died during the trial ("": none)
  campaign::TrialCounters counters;
  std::vector<campaign::TrajectoryPoint> trajectory;  // Fig. 8
};

// Before a reset the rig must be at rest: the controller's episode ended
// (EpisodeEvent END, which the optimizer obeys) and the arm idle (STOP, then
// CLEAR_FAULT if it holds after a fault) — a reset while the bucket moves is
// a fault for the arm driver. Commands carry the rig clock from BucketState.
bool QuiesceRig(uint32_t episode, dds::Writer<rockex_EpisodeEvent>& events, dds::Writer<rockex_BucketCommand>& commands,
                dds::Reader<rockex_BucketState>& bucket, uint64_t& next_command_id, std::string& why) {
  dds::Owned<rockex_EpisodeEvent> end;
  end->episode = episode;
  end->kind = rockex_EPISODE_END;
  dds::CopyString(end->outcome, "aborted");
  events.Write(*end);
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  rockex_BucketMode mode = rockex_BUCKET_MOVING;
  int64_t clock_ns = 0;
  bool have_state = false;
  auto refresh = [&] {
    for (auto& b : bucket.TakeValid(256)) {
      mode = b->mode;
      clock_ns = b->stamp_ns;
      have_state = true;
    }
  };
  auto send = [&](rockex_CommandKind kind) {
    dds::Owned<rockex_BucketCommand> c;
    c->command_id = next_command_id++;
    c->kind = kind;
    c->issued_ns = clock_ns;
    dds::CopyString(c->source, "campaign");
    commands.Write(*c);
  };
  std::this_thread::sleep_for(100ms);  // let the optimizer see END before the arm is stopped
  // At rest means idle for a settle window: a move the optimizer decided
  // before END reached it can still land after our STOP (under load, or at
  // start-up while discovery settles); it is stopped again.
  constexpr auto kSettle = 300ms;
  bool stop_sent = false, clear_sent = false;
  bool idle = false;
  auto idle_since = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < deadline) {
    bucket.WaitForData(50ms);
    refresh();
    if (!have_state) continue;
    const auto now = std::chrono::steady_clock::now();
    if (mode == rockex_BUCKET_IDLE && stop_sent) {
      if (!idle) idle_since = now;
      idle = true;
      if (now - idle_since >= kSettle) return true;
      continue;
    }
    if (idle) {  // moving again after it was stopped
      idle = false;
      stop_sent = clear_sent = false;
    }
    if (!stop_sent) {
      send(rockex_COMMAND_STOP);
      stop_sent = true;
    } else if (mode == rockex_BUCKET_HOLDING && !clear_sent) {
      send(rockex_COMMAND_CLEAR_FAULT);
      clear_sent = true;
    }
  }
  why = have_state ? std::string("arm did not come to rest (mode ") + dds::ToString(mode) + ")" : "no BucketState from the arm";
  return false;
}

// The campaign's view of the rig: readers deep enough that a campaign
// process stalled by a busy machine loses nothing of a trial (a sample
// pushed out of a keep-last history would change its record).
struct RigLink {
  explicit RigLink(dds::Participant& p, const std::string& part)
      : reset(p, part),
        controller(p, part, dds::profile::Status(4096)),
        truth(p, part, dds::profile::Sensor(8192)),
        estimate(p, part, dds::profile::Status(4096)),
        events(p, part, dds::profile::Status(4)),
        commands(p, part, dds::profile::Command()),
        bucket(p, part, dds::profile::Sensor(256)) {}
  dds::RpcClient<rockex_SimResetRequest, rockex_SimResetReply> reset;
  dds::Reader<rockex_ControllerState> controller;
  dds::Reader<rockex_GroundTruth> truth;
  dds::Reader<rockex_RockEstimate> estimate;
  dds::Writer<rockex_EpisodeEvent> events;
  dds::Writer<rockex_BucketCommand> commands;
  dds::Reader<rockex_BucketState> bucket;
  // The campaign's own commands (quiesce STOPs) in a range of their own, so
  // that their ids never collide with the optimizer's in the estimator.
  uint64_t next_command_id = uint64_t{1} << 40;
};

// One trial: reset to the scenario, wait for the controller's last decision
// and then for what its record needs (campaign::TrialRecord: all by rig
// stamps), or give up at the timeout. `dead` names a service that died
// (checked every 200 ms): the trial is then aborted, not judged.
TrialResult RunTrial(const campaign::TrialScenario& sc, double timeout_s, RigLink& rig,
                     const std::function<std::string()>& dead) {
  TrialResult r;
  r.scenario = sc;
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const uint32_t episode = static_cast<uint32_t>(sc.trial + 1);
  // Drop what earlier trials left behind.
  rig.controller.Take(4096);
  rig.truth.Take(8192);
  rig.estimate.Take(4096);

  dds::Owned<rockex_SimResetRequest> rq;
  rq->episode = episode;
  rq->soil = sc.soil == "disturbed" ? rockex_SOIL_DISTURBED : rockex_SOIL_FLAT;
  dds::CopyString(rq->rock_id, sc.rock_id);
  rq->seed = sc.seed;
  rq->rock_x_m = sc.rock_x_m;
  rq->bucket_x_m = rq->bucket_z_m = rq->bucket_theta_rad = std::numeric_limits<double>::quiet_NaN();
  auto rep = rig.reset.Call(*rq, 120s);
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
    rig.controller.WaitForData(200ms);
    drain();
  }
  drain();
  r.counters = record.counters();
  r.trajectory = record.Trajectory();
  r.length_estimate_m = record.length_estimate_m();
  if (!r.aborted.empty()) {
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

  dds::Owned<rockex_EpisodeEvent> end;
  end->episode = episode;
  end->kind = rockex_EPISODE_END;
  dds::CopyString(end->scenario, sc.soil);
  dds::CopyString(end->rock_id, sc.rock_id);
  end->rock_length_m = r.rock_length_m;
  end->seed = sc.seed;
  dds::CopyString(end->outcome, !r.aborted.empty() ? "aborted" : (r.verdict.success ? "success" : "failure"));
  rig.events.Write(*end);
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
    "rock_in_bucket,rock_clearance_m,success,aborted,reason,counters,wall_s,rig\n";
constexpr const char* kTrajectoryHeader =
    "trial,rock_id,rock_length_m,t_s,stage,bucket_x_m,bucket_z_m,bucket_theta_rad,rock_x_m,rock_z_m,"
    "rock_theta_rad,rock_in_bucket,rock_clearance_m\n";

// One rig of a campaign: its services (none with --no-spawn), the campaign's
// link to it, and the episode to end before its next trial.
struct CampaignRig {
  std::string name;
  std::unique_ptr<cli::RigStack> stack;
  std::unique_ptr<RigLink> link;
  uint32_t last_episode = 0;  // 0: the simulator's start-up scenario
};

struct FinishedTrial {
  TrialResult result;
  std::string rig;
};

void WriteTrialRow(std::ostream& csv, std::ostream& traj, const CampaignOptions& o, const FinishedTrial& f) {
  const TrialResult& r = f.result;
  const auto& sc = r.scenario;
  const int k = sc.trial;
  csv << k << "," << o.condition << "," << o.controller << "," << sc.rock_id << "," << Num(r.rock_length_m) << ","
      << sc.seed << "," << Num(sc.rock_x_m) << "," << r.final_stage << "," << r.steps << "," << Num(r.r_r_m) << ","
      << Num(r.length_estimate_m) << "," << (r.rock_in_bucket ? 1 : 0) << "," << Num(r.clearance_m) << ","
      << (r.verdict.success ? 1 : 0) << "," << (r.aborted.empty() ? "" : r.aborted) << ",\"" << r.verdict.reason
      << (r.reason.empty() || r.reason == r.verdict.reason ? "" : "; " + r.reason) << "\"," << r.counters.ToString()
      << "," << Num(r.wall_s) << "," << f.rig << "\n";
  for (const auto& pt : r.trajectory) {
    const auto& g = pt.truth;
    traj << k << "," << sc.rock_id << "," << Num(r.rock_length_m) << "," << Num(pt.t_s) << ","
         << dds::ToString(pt.stage) << "," << Num(g.bucket_x_m) << "," << Num(g.bucket_z_m) << ","
         << Num(g.bucket_theta_rad) << "," << Num(g.rock_x_m) << "," << Num(g.rock_z_m) << ","
         << Num(g.rock_theta_rad) << "," << (g.rock_in_bucket ? 1 : 0) << "," << Num(g.rock_clearance_m) << "\n";
  }
}

int RunCampaign(const CampaignOptions& o, const util::CommonOptions& common) {
  const campaign::Condition condition = campaign::ParseCondition(o.condition);
  if (o.model.empty() && !o.no_spawn) {
    // Both controllers act on the estimator's rock estimate, and the
    // estimator's transition is the GP model.
    std::fprintf(stderr, "rockex campaign: error: --model is needed (the estimator tracks the rock with it, for "
                         "either controller)\n");
    return util::kUsageError;
  }
  if (o.parallel > 1 && o.no_spawn) {
    std::fprintf(stderr, "rockex campaign: error: --parallel starts its own rigs; it cannot be used with --no-spawn\n");
    return util::kUsageError;
  }
  const int rig_count = std::min(o.parallel, o.trials);
  fs::create_directories(o.out);
  dds::Shutdown::Install();
  const fs::path log_root = fs::path(o.out) / "logs";
  // Declared before the rigs: their links' readers go before it.
  dds::Participant p(common.domain, common.dds_config);
  // One model server for every rig: the compute node of the deployment.
  std::unique_ptr<cli::RigStack> compute;
  std::vector<CampaignRig> rigs(rig_count);
  for (int i = 0; i < rig_count; ++i) rigs[i].name = rig_count == 1 ? common.rig : common.rig + "-" + std::to_string(i + 1);
  if (!o.no_spawn) {
    cli::RigStackOptions base;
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

    cli::RigStackOptions co = base;
    co.rig = common.rig;
    co.rig_services = false;
    co.log_dir = log_root.string();
    co.model_path = fs::absolute(o.model).string();
    co.model_server_id = "model-" + common.rig;
    compute = std::make_unique<cli::RigStack>(co);
    std::printf("campaign %s: starting the model server and %d rig stack%s (logs in %s)\n", o.condition.c_str(),
                rig_count, rig_count == 1 ? "" : "s", log_root.c_str());
    std::fflush(stdout);
    compute->Start();
    for (auto& rig : rigs) {
      cli::RigStackOptions so = base;
      so.rig = rig.name;
      so.spawn_model_server = false;
      so.log_dir = (rig_count == 1 ? log_root : log_root / rig.name).string();
      so.recorder = o.record;
      so.record_dir = (rig_count == 1 ? fs::path(o.out) / "recordings" : fs::path(o.out) / "recordings" / rig.name)
                          .string();
      rig.stack = std::make_unique<cli::RigStack>(so);
      rig.stack->Start();
    }
  }
  for (auto& rig : rigs) {
    rig.link = std::make_unique<RigLink>(p, dds::RigPartition(rig.name));
    if (!rig.link->reset.WaitForServer(60s)) {
      std::fprintf(stderr, "rockex campaign: error: no rig_sim answers resets on %s\n",
                   dds::RigPartition(rig.name).c_str());
      return 1;
    }
  }

  std::mutex mu;  // guards everything below that the rig workers share, and the compute stack
  std::ofstream csv(fs::path(o.out) / "trials.csv");
  csv << kTrialsHeader;
  std::ofstream traj(fs::path(o.out) / "trajectories.csv");
  traj << kTrajectoryHeader;
  std::vector<std::optional<FinishedTrial>> finished(o.trials);
  int next_trial = 0, done_trials = 0, successes = 0, ran = 0, aborted = 0, anomalous = 0, exit_code = 0;
  bool stop = false;
  std::vector<std::string> aborted_services;

  // A service of `rig` (or the shared model server) that exited; with
  // --no-spawn nothing is watched.
  auto dead = [&](CampaignRig& rig) -> std::string {
    if (compute) {
      std::lock_guard lock(mu);
      if (std::string who = compute->Dead(); !who.empty()) return who;
    }
    return rig.stack ? rig.stack->Dead() : std::string();
  };
  // A dead service is restarted before the rig's next trial (or, with
  // --stop-on-fault, ends the campaign).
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
        if (!compute->Dead().empty()) compute->Restart(who);  // another rig may have restarted it already
      } else {
        rig.stack->Restart(who);
      }
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rockex campaign: error: restarting %s: %s\n", who.c_str(), e.what());
      return false;
    }
    return true;
  };
  auto fail = [&](int code) {
    std::lock_guard lock(mu);
    stop = true;
    if (exit_code == 0) exit_code = code;
  };

  // Each rig takes the next trial as soon as it is free. A trial is a
  // function of the campaign seed and its index alone (the reset rebuilds
  // the world, every service starts a new episode at its BEGIN), so which
  // rig runs it, and after which trial, does not change its verdict.
  auto worker = [&](CampaignRig& rig) {
    int previous = -1;
    for (;;) {
      int k = 0;
      {
        std::lock_guard lock(mu);
        if (stop || next_trial >= o.trials || dds::Shutdown::Requested()) return;
        k = next_trial++;
      }
      // The simulator's default placement: 0.60 m in the full pit, 0.45 m in the small one.
      const double nominal_x = std::isfinite(o.rock_x_m) ? o.rock_x_m : (o.small_pit ? 0.45 : 0.60);
      const auto sc = campaign::MakeTrial(condition, k, o.seed, nominal_x);
      if (const std::string who = dead(rig); !who.empty() && !recover(rig, who, previous)) return fail(1);
      std::string why;
      // The rig's last episode ends before this trial begins.
      if (!QuiesceRig(rig.last_episode, rig.link->events, rig.link->commands, rig.link->bucket,
                      rig.link->next_command_id, why)) {
        std::fprintf(stderr, "rockex campaign: error: %s before trial %d: %s\n", rig.name.c_str(), k + 1, why.c_str());
        return fail(1);
      }
      FinishedTrial f{RunTrial(sc, o.trial_timeout_s, *rig.link, [&] { return dead(rig); }), rig.name};
      rig.last_episode = static_cast<uint32_t>(k + 1);
      previous = k;
      const TrialResult& r = f.result;
      if (r.reset_failed) {
        std::fprintf(stderr, "rockex campaign: error: trial %d: %s\n", k + 1, r.reason.c_str());
        return fail(1);
      }
      {
        std::lock_guard lock(mu);
        if (!r.aborted.empty()) {
          ++aborted;
          aborted_services.push_back(r.aborted);
        } else {
          ++ran;
          if (r.verdict.success) ++successes;
        }
        if (r.counters.Anomalous()) ++anomalous;
        ++done_trials;
        WriteTrialRow(csv, traj, o, f);  // in the order trials finish; sorted at the end
        csv.flush();
        traj.flush();
        std::printf("trial %d/%d  %-12s %-9s %-12s steps %3d  r_R %s m  lambda_hat %s m  %s (%s)  %.0f s  [%d/%d]%s%s\n",
                    k + 1, o.trials, sc.rock_id.c_str(), sc.soil.c_str(), r.final_stage.c_str(), r.steps,
                    Num(r.r_r_m).c_str(), Num(r.length_estimate_m).c_str(),
                    !r.aborted.empty() ? "ABORTED" : (r.verdict.success ? "SUCCESS" : "failure"),
                    r.verdict.reason.c_str(), r.wall_s, successes, ran,
                    rig_count > 1 ? ("  " + rig.name + ", " + std::to_string(done_trials) + " done").c_str() : "",
                    r.counters.Anomalous() ? ("  [" + r.counters.ToString() + "]").c_str() : "");
        std::fflush(stdout);
        finished[k] = std::move(f);
      }
      if (!r.aborted.empty() && !recover(rig, r.aborted, k)) return fail(1);
    }
  };
  if (rig_count == 1) {
    worker(rigs[0]);
  } else {
    std::vector<std::thread> threads;
    for (auto& rig : rigs) threads.emplace_back(worker, std::ref(rig));
    for (auto& t : threads) t.join();
  }
  // In trial order, so that a parallel campaign writes what a sequential one does.
  csv.close();
  traj.close();
  {
    std::ofstream sorted_csv(fs::path(o.out) / "trials.csv");
    std::ofstream sorted_traj(fs::path(o.out) / "trajectories.csv");
    sorted_csv << kTrialsHeader;
    sorted_traj << kTrajectoryHeader;
    for (const auto& f : finished) {
      if (f) WriteTrialRow(sorted_csv, sorted_traj, o, *f);
    }
  }
  if (exit_code != 0) return exit_code;
  if (ran == 0) return 1;
  const auto ci = campaign::Wilson95(successes, ran);
  std::vector<std::string> rig_names;
  for (const auto& rig : rigs) rig_names.push_back(rig.name);
  // The success rate counts judged trials only: an aborted trial (a service
  // died) is not a controller failure; it is listed beside the rate.
  nlohmann::json summary{{"condition", o.condition}, {"controller", o.controller}, {"trials", ran},
                         {"successes", successes},   {"success_rate", static_cast<double>(successes) / ran},
                         {"wilson95", {ci.low, ci.high}}, {"aborted", aborted},
                         {"aborted_services", aborted_services}, {"trials_with_anomalies", anomalous},
                         {"seed", o.seed}, {"model", o.model}, {"optimizer_args", o.optimizer_args},
                         {"rigs", rig_names}};
  std::ofstream(fs::path(o.out) / "summary.json") << summary.dump(2) << "\n";
  std::printf("\n%-24s %-9s %7s %9s %16s\n", "condition", "control", "trials", "success", "Wilson 95%");
  std::printf("%-24s %-9s %7d %9.2f     [%.2f, %.2f]\n", o.condition.c_str(), o.controller.c_str(), ran,
              static_cast<double>(successes) / ran, ci.low, ci.high);
  if (aborted > 0) std::printf("%d trial(s) aborted (a service died), not counted above\n", aborted);
  if (anomalous > 0) std::printf("%d trial(s) with anomalies: see the counters column of trials.csv\n", anomalous);
  std::printf("wrote %s/trials.csv, %s/trajectories.csv and %s/summary.json\n", o.out.c_str(), o.out.c_str(),
              o.out.c_str());
  if (cli::RunPlotScript("campaign", "campaign_plot.py", {o.out})) {
    std::printf("figure: %s/fig8_trajectories.png\n", o.out.c_str());
  }
  return 0;
}

const cli::Registrar kCampaign{
    "campaign", "capture trials on the simulator with the full service stack (Table II)",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<CampaignOptions>();
      app.add_option("--condition", o->condition, "train-rocks-flat | other-rocks-flat | train-rocks-disturbed")
          ->capture_default_str();
      app.add_option("--trials", o->trials, "number of trials")->check(CLI::Range(1, 100000))->capture_default_str();
      app.add_option("--model", o->model, "trained model (model_server is started with it)");
      app.add_option("--out", o->out, "output directory")->capture_default_str();
      app.add_option("--controller", o->controller, "gp | scripted")->check(CLI::IsMember({"gp", "scripted"}))
          ->capture_default_str();
      app.add_option("--seed", o->seed, "campaign seed (scenarios are derived from it)")->capture_default_str();
      app.add_option("--trial-timeout", o->trial_timeout_s, "seconds per trial before it is failed")->capture_default_str();
      app.add_flag("--small", o->small_pit, "small fast pit (tests, quick demo)");
      app.add_option("--approach-offset-x", o->approach_offset_x_m, "x_rb the approach stops at (m)")
          ->capture_default_str();
      app.add_option("--rock-x", o->rock_x_m, "nominal rock x (m), jittered +-2 cm per trial (default: the pit's)");
      app.add_option("--r-s", o->capture_radius_m, "capture radius r_S (m): the scoop starts once r_R < r_S")
          ->check(util::Positive())
          ->capture_default_str();
      app.add_option("--optimizer-arg", o->optimizer_args,
                     "extra rockex-optimizer flag (repeat; --optimizer-arg=--phi-min=-0.5)");
      app.add_flag("--record", o->record, "also run the recorder (MCAP under OUT/recordings)");
      app.add_option("--cache-dir", o->cache_dir, "settled-soil cache directory for rig_sim");
      app.add_flag("--no-spawn", o->no_spawn, "use services already running on this domain/rig");
      app.add_option("--parallel", o->parallel,
                     "rigs at once (each its own simulator and services, one model server for all); the verdicts "
                     "are those of a sequential run")
          ->check(CLI::Range(1, 16))
          ->capture_default_str();
      app.add_flag("--stop-on-fault", o->stop_on_fault,
                   "stop the campaign when a service dies (default: the trial is recorded as aborted, the "
                   "service restarted, and the campaign goes on)");
      return [o, &common] { return RunCampaign(*o, common); };
    }};
}  // namespace
