// A campaign, a collection and a lambda study are functions of (build,
// model, seed, flags): each is run twice, every service its own process on
// real DDS and real NatNet UDP, the second time while two busy processes
// keep both cores loaded, and the outputs must be identical apart from
// wall-clock columns; a campaign on two rigs at once gives the verdicts of
// the sequential one. A service killed with SIGKILL in the middle of a trial
// makes that trial "aborted" (named, not counted in the success rate), the
// service is restarted and the campaign goes on.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "process.h"
#include "recording/mcap_reader.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

using test::RunCommand;
std::string Join(const std::vector<std::string>& lines) { return test::JoinLines(lines); }

std::string ReadFile(const fs::path& p) { return test::ReadFile(p.string()); }

using test::SplitCsvLine;

// The CSV's lines with the named columns removed (wall-clock ones).
std::vector<std::string> CsvWithout(const fs::path& p, const std::vector<std::string>& drop) {
  std::ifstream f(p);
  std::string line;
  std::vector<std::string> out;
  std::vector<bool> keep;
  while (std::getline(f, line)) {
    const auto cells = SplitCsvLine(line);
    if (keep.empty()) {
      for (const auto& c : cells) keep.push_back(std::find(drop.begin(), drop.end(), c) == drop.end());
    }
    std::string kept;
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i < keep.size() && !keep[i]) continue;
      kept += cells[i] + ",";
    }
    out.push_back(kept);
  }
  return out;
}

// Row k (0-based, after the header) of a CSV, by column name.
std::map<std::string, std::string> Row(std::size_t k, const fs::path& p) {
  std::ifstream f(p);
  std::string head, line;
  std::getline(f, head);
  for (std::size_t i = 0; i <= k; ++i) {
    if (!std::getline(f, line)) line.clear();
  }
  const auto h = SplitCsvLine(head), c = SplitCsvLine(line);
  std::map<std::string, std::string> row;
  for (std::size_t i = 0; i < h.size(); ++i) row[h[i]] = i < c.size() ? c[i] : "";
  return row;
}

// Two busy processes (both cores), bounded in time, stopped by the destructor.
class CpuLoad {
 public:
  CpuLoad() {
    for (int i = 0; i < 2; ++i) {
      burners_.push_back(std::make_unique<test::Process>(std::vector<std::string>{
          "/bin/sh", "-c", "end=$(( $(date +%s) + 900 )); while [ $(date +%s) -lt $end ]; do :; done"}));
    }
  }
  ~CpuLoad() {
    for (auto& b : burners_) {
      b->Signal(SIGKILL);
      b->Wait(5s);
    }
  }

 private:
  std::vector<std::unique_ptr<test::Process>> burners_;
};

class Reproducible : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("reproducible_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() {  // kept when a test failed, to look at
    if (::testing::UnitTest::GetInstance()->failed_test_count() == 0) fs::remove_all(dir_);
  }
  std::vector<std::string> Rockex(std::vector<std::string> args, const std::string& rig) const {
    std::vector<std::string> argv = {test::BinPath("rockex"), "--domain", std::to_string(test::TestDomain()),
                                     "--rig", rig, "--log-level", "warn"};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  void Collect(const std::string& name) {
    int rc = -1;
    const auto out = RunCommand(Rockex({"collect", "--spawn-rig", "--sim-small", "--episodes", "4", "--steps", "20",
                                    "--out", (dir_ / name).string(), "--seed", "11"},
                                   name + std::to_string(::getpid())),
                            900s, rc);
    ASSERT_EQ(rc, 0) << Join(out);
    const auto ds = RunCommand({test::BinPath("rockex"), "dataset", "--in", (dir_ / name).string(), "--out",
                            (dir_ / (name + ".csv")).string()},
                           300s, rc);
    ASSERT_EQ(rc, 0) << Join(ds);
  }
  // A small-pit campaign; its stdout.
  std::string Campaign(const std::string& name, const std::string& controller, int trials,
                       const std::function<void(test::Process&)>& during = {}, std::vector<std::string> extra = {}) {
    const std::string rig = name + std::to_string(::getpid());
    std::vector<std::string> args{"campaign", "--condition", "train-rocks-flat", "--trials", std::to_string(trials),
                                  "--model", (dir_ / "m.pb").string(), "--controller", controller, "--small", "--out",
                                  (dir_ / name).string(), "--seed", "77", "--trial-timeout", "300"};
    args.insert(args.end(), extra.begin(), extra.end());
    test::Process p(Rockex(args, rig));
    if (during) during(p);
    const auto lines = p.ReadAll(1200s);
    const auto rc = p.Wait(30s);
    EXPECT_EQ(rc, std::optional<int>(0)) << Join(lines);
    return Join(lines);
  }
  static fs::path dir_;
};
fs::path Reproducible::dir_;

// Runs in name order: the first collection trains the model the others use.
TEST_F(Reproducible, A_CollectUnderLoadGivesTheSameDataset) {
  Collect("rec_a");
  {
    CpuLoad load;
    Collect("rec_b");
  }
  const std::string a = ReadFile(dir_ / "rec_a.csv"), b = ReadFile(dir_ / "rec_b.csv");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b) << "datasets of one seed differ (rec_a.csv, rec_b.csv in " << dir_ << ")";
  int rc = -1;
  const auto out = RunCommand({test::BinPath("rockex"), "train", "--data", (dir_ / "rec_a.csv").string(), "--out",
                           (dir_ / "m.pb").string(), "--restarts", "1"},
                          600s, rc);
  ASSERT_EQ(rc, 0) << Join(out);
}

TEST_F(Reproducible, B_LambdaStudyOnTheSameRecordingsIsTheSame) {
  ASSERT_TRUE(fs::exists(dir_ / "m.pb"));
  for (const char* name : {"study_a", "study_b"}) {
    int rc = -1;
    const auto out = RunCommand({test::BinPath("rockex"), "lambda-study", "--model", (dir_ / "m.pb").string(),
                             "--recordings", (dir_ / "rec_a").string(), "--no-plot", "--out", (dir_ / name).string()},
                            600s, rc);
    ASSERT_EQ(rc, 0) << Join(out);
  }
  for (const char* f : {"lambda_trials.csv", "lambda_steps.csv", "nis_steps.csv"}) {
    const std::string a = ReadFile(dir_ / "study_a" / f);
    EXPECT_FALSE(a.empty()) << f;
    EXPECT_EQ(a, ReadFile(dir_ / "study_b" / f)) << f;
  }
}

TEST_F(Reproducible, C_CampaignsUnderLoadGiveTheSameTrialsAndTrajectories) {
  ASSERT_TRUE(fs::exists(dir_ / "m.pb"));
  for (const char* controller : {"gp", "scripted"}) {
    const std::string a = std::string("camp_") + controller + "_a", b = std::string("camp_") + controller + "_b";
    Campaign(a, controller, 2);
    {
      CpuLoad load;
      Campaign(b, controller, 2);
    }
    // Each run is its own rig (its name in the rig column).
    const auto ta = CsvWithout(dir_ / a / "trials.csv", {"wall_s", "rig"});
    ASSERT_EQ(ta.size(), 3u) << "header and 2 trials";
    EXPECT_EQ(ta, CsvWithout(dir_ / b / "trials.csv", {"wall_s", "rig"})) << controller;
    const std::string ja = ReadFile(dir_ / a / "trajectories.csv");
    EXPECT_GT(std::count(ja.begin(), ja.end(), '\n'), 20) << controller;
    EXPECT_EQ(ja, ReadFile(dir_ / b / "trajectories.csv")) << controller;
    for (std::size_t k = 0; k < 2; ++k) {
      const auto row = Row(k, dir_ / a / "trials.csv");
      EXPECT_TRUE(row.at("final_stage") == "STAGE_DONE" || row.at("final_stage") == "STAGE_FAILED") << controller;
      EXPECT_NE(row.at("counters").find("syncs=1 "), std::string::npos) << row.at("counters");
      EXPECT_NE(row.at("counters").find("no_pose=0 "), std::string::npos) << row.at("counters");
    }
  }
}

// Trial 2 runs on a rig of its own, as that rig's first trial, while trial 1
// runs on the other: a trial's verdict and trajectory must not depend on the
// rig or on the trials before it on that rig (the rig clock runs on across
// resets; each rig_sim, estimator and optimizer has its own history).
TEST_F(Reproducible, C2_AParallelCampaignGivesTheVerdictsOfTheSequentialOne) {
  ASSERT_TRUE(fs::exists(dir_ / "camp_gp_a" / "trials.csv")) << "runs after C";
  const std::string out = Campaign("camp_gp_parallel", "gp", 2, {}, {"--parallel", "2"});
  EXPECT_NE(out.find("2 rig stacks"), std::string::npos) << out;
  const auto seq = CsvWithout(dir_ / "camp_gp_a" / "trials.csv", {"wall_s", "rig"});
  ASSERT_EQ(seq.size(), 3u);
  EXPECT_EQ(seq, CsvWithout(dir_ / "camp_gp_parallel" / "trials.csv", {"wall_s", "rig"}));
  EXPECT_EQ(ReadFile(dir_ / "camp_gp_a" / "trajectories.csv"),
            ReadFile(dir_ / "camp_gp_parallel" / "trajectories.csv"));
  std::set<std::string> rigs;
  for (std::size_t k = 0; k < 2; ++k) rigs.insert(Row(k, dir_ / "camp_gp_parallel" / "trials.csv").at("rig"));
  EXPECT_EQ(rigs.size(), 2u) << "each trial on its own rig";
}

TEST_F(Reproducible, D_AServiceKilledMidTrialAbortsThatTrialAndTheCampaignGoesOn) {
  ASSERT_TRUE(fs::exists(dir_ / "m.pb"));
  const std::string name = "camp_kill";
  const std::string rig = name + std::to_string(::getpid());
  // The controller's decisions, to kill the estimator a moment into trial 2.
  dds::Participant dp(test::TestDomain());
  dds::Reader<rockex_ControllerState> decisions(dp, dds::RigPartition(rig), dds::profile::Recorder(4096));
  const std::string all = Campaign(name, "scripted", 3, [&](test::Process& p) {
    ASSERT_TRUE(p.WaitFor("trial 1/3", 600s));
    // Trial 2 starts after trial 1's line: its first controller decision
    // after the sync step (the episodes so far: 0, the start-up, and 1).
    bool into_trial_2 = false;
    const auto until = std::chrono::steady_clock::now() + 300s;
    while (!into_trial_2 && std::chrono::steady_clock::now() < until) {
      decisions.WaitForData(1s);
      for (auto& d : decisions.TakeValid()) {
        into_trial_2 = into_trial_2 || (d->episode >= 2 && d->note == rockex_DECISION_CONTROLLER);
      }
    }
    ASSERT_TRUE(into_trial_2) << "no decision of trial 2";
    int rc = -1;
    RunCommand({"/usr/bin/pkill", "-KILL", "-f", "rockex-estimator .*--rig " + rig}, 10s, rc);
    ASSERT_EQ(rc, 0) << "no estimator of rig " << rig << " to kill";
  });
  EXPECT_NE(all.find("estimator died during trial 2"), std::string::npos) << all;
  ASSERT_EQ(CsvWithout(dir_ / name / "trials.csv", {}).size(), 4u) << all;
  const auto t1 = Row(1, dir_ / name / "trials.csv");
  EXPECT_EQ(t1.at("aborted"), "estimator") << all;
  EXPECT_EQ(t1.at("success"), "0");
  EXPECT_NE(t1.at("reason").find("aborted"), std::string::npos) << t1.at("reason");
  const auto t2 = Row(2, dir_ / name / "trials.csv");
  EXPECT_EQ(t2.at("aborted"), "");
  EXPECT_TRUE(t2.at("final_stage") == "STAGE_DONE" || t2.at("final_stage") == "STAGE_FAILED") << all;
  nlohmann::json summary;
  std::ifstream(dir_ / name / "summary.json") >> summary;
  EXPECT_EQ(summary["trials"], 2) << "an aborted trial is not a judged one";
  EXPECT_EQ(summary["aborted"], 1);
  EXPECT_EQ(summary["aborted_services"][0], "estimator");
}

// Every message of `topics` (by dds_topic) in the recordings of `dir` whose
// file name contains `episode_tag` ("": all), as (topic, payload), files in
// name order and each in log order.
std::vector<std::pair<std::string, std::string>> Messages(const fs::path& dir, const std::string& episode_tag,
                                                          const std::set<std::string>& topics) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap" && e.path().filename().string().find(episode_tag) != std::string::npos) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& f : files) {
    recording::McapReader reader(f.string());
    std::map<uint16_t, std::string> names;
    for (const auto& [id, ch] : reader.channels()) {
      auto it = ch.metadata.find("dds_topic");
      const std::string t = it != ch.metadata.end() ? it->second : ch.topic;
      if (topics.count(t) != 0) names[id] = t;
    }
    reader.ForEachMessage({}, [&](const recording::MessageView& m) {
      auto it = names.find(m.channel_id);
      if (it == names.end()) return;
      out.emplace_back(it->second, std::string(m.data.begin(), m.data.end()));
    });
  }
  return out;
}

// `rockex replay` through the services: a recorded GP trial's rig inputs
// (RockPose, BucketState, BucketCommand, EpisodeEvent) replayed into a fresh
// estimator (same model, same server id, another DDS domain) while a second
// recorder records; the replayed topics arrive as recorded, message for
// message, and the estimator's outputs equal those it gave live.
TEST_F(Reproducible, E_ReplayThroughTheEstimatorGivesTheRecordedEstimates) {
  ASSERT_TRUE(fs::exists(dir_ / "m.pb"));
  const std::string rig = "replay" + std::to_string(::getpid());
  {
    int rc = -1;
    const auto out = RunCommand(Rockex({"campaign", "--condition", "train-rocks-flat", "--trials", "1", "--model",
                                    (dir_ / "m.pb").string(), "--controller", "gp", "--small", "--record", "--out",
                                    (dir_ / "live").string(), "--seed", "5", "--trial-timeout", "300"},
                                   rig),
                            900s, rc);
    ASSERT_EQ(rc, 0) << Join(out);
  }
  // Both episodes' files, in order: which file a message lands in depends on
  // when it reached the recorder (the reset's frame is stamped at the BEGIN
  // and may be recorded before it), so the replay feeds them all and the
  // comparison is over the whole recording.
  const fs::path live = dir_ / "live" / "recordings";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(live)) {
    if (e.path().extension() == ".mcap") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_EQ(files.size(), 2u) << "the start-up episode and the trial in " << live;

  // A second rig stack of just the estimator, on another domain.
  const std::string domain = std::to_string(test::TestDomain(1));
  auto service = [&](const std::string& name, std::vector<std::string> args) {
    std::vector<std::string> argv = {test::BinPath("rockex-" + name), "--domain", domain, "--rig", rig, "--log-level",
                                     "warn"};
    argv.insert(argv.end(), args.begin(), args.end());
    return std::make_unique<test::Process>(argv, std::vector<std::string>{}, (dir_ / (name + "-replay.log")).string());
  };
  const fs::path again = dir_ / "replayed";
  auto recorder = service("recorder", {"--out", again.string()});
  ASSERT_TRUE(recorder->WaitFor("recording", 30s));
  auto model = service("model_server", {"--model", (dir_ / "m.pb").string(), "--server-id", "model-" + rig});
  ASSERT_TRUE(model->WaitFor("ready", 60s));
  auto estimator = service("estimator", {"--predict-timeout-ms", "5000", "--wait-for-server-s", "10"});
  ASSERT_TRUE(estimator->WaitFor("ready", 60s));
  const auto est_a = Messages(live, "", {"RockEstimate"});
  ASSERT_GT(est_a.size(), 3u);
  dds::Participant dp(std::stoi(domain));
  dds::Reader<rockex_RockEstimate> replayed(dp, dds::RigPartition(rig), dds::profile::Recorder(4096));
  ASSERT_TRUE(replayed.WaitForWriters(1, 30s));
  for (const auto& f : files) {
    int rc = -1;
    const auto out = RunCommand({test::BinPath("rockex"), "--domain", domain, "--rig", rig, "replay", f.string(),
                                 "--topics", "RockPose,BucketState,BucketCommand,EpisodeEvent"},
                                600s, rc);
    ASSERT_EQ(rc, 0) << Join(out);
  }
  // The estimator's last estimate (as many as it gave live; the recorder
  // takes them from the same writer), then stop.
  std::size_t estimates = 0;
  for (const auto until = std::chrono::steady_clock::now() + 60s;
       estimates < est_a.size() && std::chrono::steady_clock::now() < until;) {
    replayed.WaitForData(1s);
    estimates += replayed.TakeValid(4096).size();
  }
  EXPECT_EQ(estimates, est_a.size()) << "replayed estimates seen by the test";
  estimator->Signal(SIGTERM);
  estimator->Wait(10s);
  recorder->Signal(SIGTERM);
  ASSERT_TRUE(recorder->Wait(30s));

  const std::set<std::string> inputs = {"RockPose", "BucketState", "BucketCommand", "EpisodeEvent"};
  const auto a = Messages(live, "", inputs), b = Messages(again, "", inputs);
  ASSERT_GT(a.size(), 100u);
  std::map<std::string, std::vector<std::string>> by_a, by_b;
  for (const auto& [t, d] : a) by_a[t].push_back(d);
  for (const auto& [t, d] : b) by_b[t].push_back(d);
  for (const auto& t : inputs) {
    EXPECT_EQ(by_a[t].size(), by_b[t].size()) << t;
    EXPECT_TRUE(by_a[t] == by_b[t]) << t << ": replayed samples differ from the recorded ones";
  }
  const auto est_b = Messages(again, "", {"RockEstimate"});
  ASSERT_EQ(est_a.size(), est_b.size());
  for (std::size_t i = 0; i < est_a.size(); ++i) {
    EXPECT_EQ(est_a[i].second, est_b[i].second) << "estimate " << i << " differs from the live one";
  }
}

}  // namespace
}  // namespace rockex
