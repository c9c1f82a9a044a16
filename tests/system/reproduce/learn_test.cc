// `rockex learn` on the small pit, every step real: a tiny random
// collection trains the first model; one round of 2 learning trials on 2
// rigs, their ENGAGE steps added, a refit, a hot swap into the running model
// server. The next trials' estimates must come from the new model (version
// 2, more rows), the model must have grown by exactly the rows the round's
// extraction kept, and no rig service may have been restarted. The random
// collection is one episode longer than the first model's data: the
// random-collection baseline of the final point is trained on its first rows,
// as many as the learned model has (or all of them), served in between and
// swapped back.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "process.h"

namespace rockex {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string ReadFile(const fs::path& p) { return test::ReadFile(p.string()); }

// Rows of a CSV by header name.
std::vector<std::map<std::string, std::string>> Rows(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::getline(f, line);
  const auto head = test::SplitCsvLine(line);
  std::vector<std::map<std::string, std::string>> out;
  while (std::getline(f, line)) {
    if (line.empty()) continue;
    const auto cells = test::SplitCsvLine(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < head.size() && i < cells.size(); ++i) row[head[i]] = cells[i];
    out.push_back(row);
  }
  return out;
}

std::size_t Count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto pos = text.find(needle); pos != std::string::npos; pos = text.find(needle, pos + 1)) ++n;
  return n;
}

TEST(Learn, ARoundAddsItsEngageStepsAndTheNextTrialsUseTheSwappedModel) {
  const fs::path dir = fs::temp_directory_path() / ("learn_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string rig = "ln" + std::to_string(::getpid());
  auto rockex = [&](std::vector<std::string> args) {
    std::vector<std::string> argv{test::BinPath("rockex"), "--domain", std::to_string(test::TestDomain()), "--rig",
                                  rig, "--log-level", "warn"};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  };
  int rc = -1;
  auto out = test::RunCommand(rockex({"collect", "--spawn-rig", "--sim-small", "--episodes", "3", "--steps", "10",
                                      "--seed", "33", "--out", (dir / "rec").string()}),
                              600s, rc);
  ASSERT_EQ(rc, 0) << test::JoinLines(out);
  out = test::RunCommand({test::BinPath("rockex"), "dataset", "--in", (dir / "rec").string(), "--out",
                          (dir / "random.csv").string()},
                         120s, rc);
  ASSERT_EQ(rc, 0) << test::JoinLines(out);
  // d0: the rows of the first two episodes (the file is in episode order).
  {
    std::ifstream in(dir / "random.csv");
    std::ofstream d0(dir / "d0.csv");
    std::string line;
    std::getline(in, line);
    const auto head = test::SplitCsvLine(line);
    const auto ep = std::find(head.begin(), head.end(), "episode") - head.begin();
    ASSERT_LT(static_cast<std::size_t>(ep), head.size()) << line;
    d0 << line << "\n";
    while (std::getline(in, line)) {
      if (!line.empty() && std::stol(test::SplitCsvLine(line).at(ep)) <= 2) d0 << line << "\n";
    }
  }
  const long rows_random = static_cast<long>(Rows(dir / "random.csv").size());
  out = test::RunCommand({test::BinPath("rockex"), "train", "--data", (dir / "d0.csv").string(), "--out",
                          (dir / "m0.pb").string(), "--restarts", "1"},
                         300s, rc);
  ASSERT_EQ(rc, 0) << test::JoinLines(out);
  const long rows0 = static_cast<long>(Rows(dir / "d0.csv").size());
  ASSERT_GT(rows0, 10);

  out = test::RunCommand(rockex({"learn", "--small", "--data", (dir / "d0.csv").string(), "--model",
                                 (dir / "m0.pb").string(), "--rounds", "1", "--trials-per-round", "2",
                                 "--eval-trials", "1", "--learn-conditions", "train-rocks-flat",
                                 "--eval-conditions", "train-rocks-flat", "--parallel", "2", "--learn-seed", "700",
                                 "--seed", "701", "--random-data", (dir / "random.csv").string(), "--out",
                                 (dir / "learn").string()}),
                         900s, rc);
  const std::string log = test::JoinLines(out);
  ASSERT_EQ(rc, 0) << log;

  ASSERT_GT(rows_random, rows0) << "the third episode adds rows";
  const auto curve = Rows(dir / "learn" / "learning.csv");
  ASSERT_EQ(curve.size(), 3u) << log;
  EXPECT_EQ(curve[0].at("round"), "0");
  EXPECT_EQ(curve[0].at("source"), "learned");
  EXPECT_EQ(curve[1].at("source"), "learned");
  EXPECT_EQ(std::stol(curve[0].at("model_rows")), rows0);
  EXPECT_EQ(curve[0].at("model_version"), "1");
  const long added = std::stol(curve[1].at("engage_rows_added"));
  EXPECT_GT(added, 0) << "two GP trials take ENGAGE steps";
  EXPECT_EQ(static_cast<long>(Rows(dir / "learn" / "round-1" / "engage.csv").size()), added);
  EXPECT_EQ(std::stol(curve[1].at("model_rows")), rows0 + added);
  EXPECT_EQ(static_cast<long>(Rows(dir / "learn" / "round-1" / "dataset.csv").size()), rows0 + added);
  EXPECT_EQ(curve[1].at("model_version"), "2");
  // The random-collection baseline of the final point: as many rows as the
  // learned model (or all the random rows), its own model, version 3.
  EXPECT_EQ(curve[2].at("round"), "1");
  EXPECT_EQ(curve[2].at("source"), "random");
  EXPECT_EQ(std::stol(curve[2].at("model_rows")), std::min(rows0 + added, rows_random));
  EXPECT_EQ(curve[2].at("model_version"), "3");
  EXPECT_EQ(static_cast<long>(Rows(dir / "learn" / "final" / "random" / "dataset.csv").size()),
            std::min(rows0 + added, rows_random));
  for (const auto& row : Rows(dir / "learn" / "final" / "random" / "eval-train-rocks-flat" / "trials.csv")) {
    EXPECT_EQ(row.at("model_version"), "3");
  }

  // The evaluation before the swap ran on version 1, the one after on 2.
  for (const auto& row : Rows(dir / "learn" / "round-1" / "eval-train-rocks-flat" / "trials.csv")) {
    EXPECT_EQ(row.at("model_version"), "1");
  }
  const auto after = Rows(dir / "learn" / "final" / "eval-train-rocks-flat" / "trials.csv");
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].at("model_version"), "2") << "the next trial's predictions come from the swapped model";
  const std::string server = ReadFile(dir / "learn" / "logs" / "model_server.log");
  EXPECT_NE(server.find("hot swap: model"), std::string::npos) << server;
  // "hot swap: model H version 2 from P (exact, N=..., M=0)"
  EXPECT_NE(server.find("(exact, N=" + std::to_string(rows0 + added) + ", M=0)"), std::string::npos) << server;
  // No rig service was restarted: each started once on each rig.
  for (const char* r : {"-1", "-2"}) {
    for (const char* service : {"rig_sim", "arm_driver", "estimator", "optimizer"}) {
      const std::string slog = ReadFile(dir / "learn" / "logs" / (rig + r) / (std::string(service) + ".log"));
      EXPECT_EQ(Count(slog, "] started: "), 1u) << rig << r << " " << service;
    }
  }
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
