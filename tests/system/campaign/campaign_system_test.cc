// System test of the capture loop (issue 7): a small model is trained from
// data collected on the simulated rig, then `rockex campaign --trials 3`
// runs the whole stack — model_server, rig_sim, arm_driver, mocap_bridge,
// estimator, optimizer — as separate processes on real DDS. It asserts that
// the loop completed every trial with a verdict judged from ground truth
// (not what the verdicts are: campaign numbers are reported, not asserted),
// that each trial left a ground-truth trajectory, and that the optimizer
// engaged with the model (round trips to the model server).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "process.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

using test::RunCommand;
std::string Join(const std::vector<std::string>& lines) { return test::JoinLines(lines); }

std::vector<std::map<std::string, std::string>> ReadCsv(const fs::path& path) {
  std::ifstream f(path);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  const auto split = test::SplitCsvLine;
  if (!std::getline(f, line)) return rows;
  header = split(line);
  while (std::getline(f, line)) {
    const auto cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

TEST(CampaignSystem, ThreeTrialsEachEndWithAVerdict) {
  const fs::path dir = fs::temp_directory_path() / ("campaign_system_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string rockex = test::BinPath("rockex");
  const std::string domain = std::to_string(test::TestDomain());
  const std::string rig = "camp" + std::to_string(::getpid());
  const std::vector<std::string> common = {rockex, "--domain", domain, "--rig", rig, "--log-level", "warn"};
  auto with = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = common;
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  };
  int rc = -1;
  auto out = RunCommand(with({"collect", "--spawn-rig", "--sim-small", "--episodes", "4", "--steps", "20", "--out",
                       (dir / "rec").string(), "--seed", "11", "--limits", "0.02,0.02,0.05"}),
                 600s, rc);
  ASSERT_EQ(rc, 0) << Join(out);
  out = RunCommand({rockex, "dataset", "--in", (dir / "rec").string(), "--out", (dir / "train.csv").string()}, 120s, rc);
  ASSERT_EQ(rc, 0) << Join(out);
  out = RunCommand({rockex, "train", "--data", (dir / "train.csv").string(), "--out", (dir / "m.pb").string(), "--restarts",
             "1"},
            300s, rc);
  ASSERT_EQ(rc, 0) << Join(out);

  const fs::path camp = dir / "campaign";
  out = RunCommand(with({"campaign", "--condition", "train-rocks-flat", "--trials", "3", "--model", (dir / "m.pb").string(),
                  "--controller", "gp", "--small", "--out", camp.string(), "--seed", "3", "--trial-timeout", "240"}),
            900s, rc);
  const std::string all = Join(out);
  ASSERT_EQ(rc, 0) << all;

  // A progress line per trial, and the table.
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NE(all.find("trial " + std::to_string(k) + "/3"), std::string::npos) << all;
  }
  EXPECT_NE(all.find("Wilson 95%"), std::string::npos) << all;

  const auto trials = ReadCsv(camp / "trials.csv");
  ASSERT_EQ(trials.size(), 3u) << all;
  int successes = 0;
  std::set<std::string> rocks;
  for (const auto& t : trials) {
    // The loop ran to the end: the controller finished (DONE) or gave up
    // (FAILED) — not a timeout, not a dead service, not a missing judge.
    EXPECT_TRUE(t.at("final_stage") == "STAGE_DONE" || t.at("final_stage") == "STAGE_FAILED") << t.at("final_stage");
    EXPECT_EQ(t.at("reason").find("timed out"), std::string::npos) << t.at("reason");
    EXPECT_EQ(t.at("reason").find("no ground truth"), std::string::npos) << t.at("reason");
    EXPECT_FALSE(t.at("reason").empty());
    EXPECT_TRUE(t.at("success") == "0" || t.at("success") == "1");
    EXPECT_GT(std::stoi(t.at("steps")), 2) << "the controller never got past the approach: " << t.at("reason");
    EXPECT_FALSE(t.at("length_estimate_m").empty()) << "no RockEstimate reached the campaign";
    EXPECT_FALSE(t.at("rock_clearance_m").empty()) << "no GroundTruth judged this trial";
    successes += t.at("success") == "1";
    rocks.insert(t.at("rock_id"));
  }
  EXPECT_EQ(rocks, (std::set<std::string>{"train_small", "train_large"}));  // train-rocks-flat alternates them

  nlohmann::json summary;
  std::ifstream(camp / "summary.json") >> summary;
  EXPECT_EQ(summary["trials"], 3);
  EXPECT_EQ(summary["successes"], successes);
  EXPECT_EQ(summary["controller"], "gp");
  const double lo = summary["wilson95"][0], hi = summary["wilson95"][1];
  EXPECT_LE(lo, summary["success_rate"].get<double>());
  EXPECT_GE(hi, summary["success_rate"].get<double>());

  // Each trial left a ground-truth trajectory that reaches ENGAGE.
  const auto traj = ReadCsv(camp / "trajectories.csv");
  std::map<std::string, int> per_trial;
  std::set<std::string> engaged;
  for (const auto& p : traj) {
    ++per_trial[p.at("trial")];
    if (p.at("stage") == "STAGE_ENGAGE") engaged.insert(p.at("trial"));
  }
  EXPECT_EQ(per_trial.size(), 3u);
  for (const auto& [trial, n] : per_trial) EXPECT_GT(n, 10) << "trial " << trial;
  EXPECT_EQ(engaged.size(), 3u);

  // The optimizer asked the model server (the GP controller really ran).
  std::ifstream log(camp / "logs" / "optimizer.log");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_NE(ss.str().find("model round trips"), std::string::npos) << ss.str().substr(0, 2000);
  EXPECT_EQ(ss.str().find("(0 model round trips)"), std::string::npos) << "the optimizer never called the model";
  // Every episode's estimate starts from its own scene: the rock ~0.3 m ahead
  // of the capture point, not the previous episode's rock in the bucket
  // (x_rb < 0.1), whose last frame once shared the new BEGIN's rig stamp.
  std::ifstream est_log(camp / "logs" / "estimator.log");
  int inits = 0;
  for (std::string line; std::getline(est_log, line);) {
    if (line.find("initialised from the measurement") == std::string::npos) continue;
    const std::size_t at = line.find("x_rb ");
    ASSERT_NE(at, std::string::npos) << line;
    ++inits;
    EXPECT_GT(std::stod(line.substr(at + 5)), 0.1) << "initialised from a stale pose: " << line;
  }
  EXPECT_GE(inits, 3);
  std::printf("campaign system test: %d/3 captured\n", successes);
  if (::testing::Test::HasFailure()) {
    // What a person needs to see why: every trial's row, and where the logs are.
    std::ifstream rows(camp / "trials.csv");
    std::printf("%s\nlogs kept in %s\n", std::string(std::istreambuf_iterator<char>(rows), {}).c_str(),
                (camp / "logs").c_str());
    return;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
