// `rockex reproduce table2` on the small pit, every step real: collect 2
// episodes of 10 random motions, extract, train, then the paper's controller
// and the scripted push on train-rocks-flat, 2 trials each with 2 rigs at
// once. The table's cells must be those of the campaigns' own trials.csv,
// the JSON must carry the model hash, seeds and per-rock rates, and a rerun
// with the same flags must not run any campaign again. A row with its own
// model (kinematic: train --mean bucket_kinematic) added afterwards trains
// that model on the same dataset and runs only its own cell.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "process.h"

namespace rockex {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

std::string ReadFile(const fs::path& p) { return test::ReadFile(p.string()); }

int CountRows(const fs::path& csv) {
  std::ifstream f(csv);
  std::string line;
  int n = -1;  // header
  while (std::getline(f, line)) n += line.empty() ? 0 : 1;
  return n;
}

TEST(Reproduce, Table2FromCollectionToFigureAndAResumeRunsNothingAgain) {
  const fs::path dir = fs::temp_directory_path() / ("reproduce_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::vector<std::string> argv{test::BinPath("rockex"), "--domain", std::to_string(test::TestDomain()),
                                      "--rig", "rp" + std::to_string(::getpid()), "--log-level", "warn",
                                      "reproduce", "table2", "--small", "--rows", "20", "--steps-per-episode", "10",
                                      "--train-restarts", "1", "--trials", "2", "--parallel", "2", "--conditions",
                                      "train-rocks-flat", "--variants", "scripted", "--seed", "91",
                                      "--out", dir.string()};
  int rc = -1;
  const auto lines = test::RunCommand(argv, 1000s, rc);
  const std::string out = test::JoinLines(lines);
  ASSERT_EQ(rc, 0) << out;
  for (const char* step : {"== 1/5 collecting 2 episodes", "== 2/5 extracting", "== 3/5 training",
                           "== 4/5 paper on train-rocks-flat", "== 5/5 scripted on train-rocks-flat"}) {
    EXPECT_NE(out.find(step), std::string::npos) << step << "\n" << out;
  }
  EXPECT_GT(CountRows(dir / "data" / "dataset.csv"), 10);
  const auto doc = nlohmann::json::parse(ReadFile(dir / "table.json"));
  EXPECT_EQ(doc.at("trials_per_cell"), 2);
  EXPECT_EQ(doc.at("evaluation_seed"), 91);
  EXPECT_EQ(doc.at("recipe").at("episodes"), 2);
  const std::string hash = doc.at("model_hash");
  EXPECT_EQ(hash.rfind("fnv1a64:", 0), 0u) << hash;
  ASSERT_EQ(doc.at("cells").size(), 2u);
  for (const auto& cell : doc.at("cells")) {
    const std::string variant = cell.at("variant");
    const fs::path cdir = dir / "cells" / variant / "train-rocks-flat";
    const auto summary = nlohmann::json::parse(ReadFile(cdir / "summary.json"));
    EXPECT_EQ(cell.at("trials"), summary.at("trials")) << variant;
    EXPECT_EQ(cell.at("successes"), summary.at("successes")) << variant;
    EXPECT_EQ(summary.at("rigs").size(), 2u) << variant;
    EXPECT_EQ(cell.at("model_hash"), hash);
    int per_rock = 0;
    for (const auto& [rock, r] : cell.at("per_rock").items()) per_rock += r.at("trials").get<int>();
    EXPECT_EQ(per_rock, cell.at("trials").get<int>()) << variant;
    int failures = 0;
    for (const auto& [why, n] : cell.at("failures").items()) failures += n.get<int>();
    EXPECT_EQ(failures, cell.at("trials").get<int>() - cell.at("successes").get<int>()) << variant;
  }
  EXPECT_EQ(doc.at("cells")[0].at("variant"), "paper") << "the paper's method is always a row";
  const std::string md = ReadFile(dir / "table.md");
  EXPECT_NE(md.find("| train-rocks-flat |"), std::string::npos) << md;
  EXPECT_NE(md.find("| paper (reported) |"), std::string::npos) << md;
  EXPECT_TRUE(fs::exists(dir / "table2.png")) << out;

  // Resume: everything is there, nothing runs again, the same table comes out.
  const auto again = test::JoinLines(test::RunCommand(argv, 300s, rc));
  ASSERT_EQ(rc, 0) << again;
  EXPECT_EQ(again.find("starting the model server"), std::string::npos) << again;
  EXPECT_NE(again.find("not run again"), std::string::npos) << again;
  EXPECT_EQ(ReadFile(dir / "table.md"), md);

  // A row with its own model: trained on the same dataset, its cell alone runs.
  std::vector<std::string> with_own = argv;
  with_own[std::find(with_own.begin(), with_own.end(), "scripted") - with_own.begin()] = "scripted,kinematic";
  const auto own = test::JoinLines(test::RunCommand(with_own, 600s, rc));
  ASSERT_EQ(rc, 0) << own;
  EXPECT_NE(own.find("training the model of kinematic on the same dataset (train --mean bucket_kinematic)"),
            std::string::npos) << own;
  EXPECT_NE(own.find("kinematic on train-rocks-flat: 2 trials"), std::string::npos) << own;
  EXPECT_EQ(own.find("paper on train-rocks-flat: 2 trials"), std::string::npos) << own;
  const fs::path own_model = dir / "models" / "mean_bucket_kinematic.pb";
  ASSERT_TRUE(fs::exists(own_model)) << own;
  int info_rc = -1;
  const auto info = nlohmann::json::parse(test::JoinLines(
      test::RunCommand({test::BinPath("rockex"), "model-info", "--model", own_model.string(), "--json"}, 60s, info_rc)));
  ASSERT_EQ(info_rc, 0);
  EXPECT_EQ(info.at("mean_function"), "bucket_kinematic");
  EXPECT_EQ(info.at("dataset_hash"), nlohmann::json::parse(test::JoinLines(test::RunCommand(
                                         {test::BinPath("rockex"), "model-info", "--model",
                                          (dir / "model.pb").string(), "--json"}, 60s, info_rc))).at("dataset_hash"));
  const auto doc2 = nlohmann::json::parse(ReadFile(dir / "table.json"));
  ASSERT_EQ(doc2.at("cells").size(), 3u);
  EXPECT_EQ(doc2.at("cells")[2].at("variant"), "kinematic");
  EXPECT_EQ(doc2.at("cells")[2].at("model_hash"), info.at("file_hash"));
  EXPECT_NE(doc2.at("cells")[2].at("model_hash"), hash);
  EXPECT_EQ(doc2.at("cells")[1].at("model_hash"), hash);
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
