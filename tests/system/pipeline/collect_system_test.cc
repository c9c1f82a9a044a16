// System test of the training-data pipeline on the simulated rig, every
// service a real process: `rockex collect --spawn-rig --sim-small --episodes 3
// --steps 20` (recorder, mocap_bridge, rig_sim, arm_driver as children)
// writes MCAP files that validate and that the npm reference reader decodes
// message for message (tests/js/mcap_decode.mjs); the recorder drops
// nothing; `rockex dataset` yields 60 rows whose displacements match the
// simulator's GroundTruth within the mocap noise.
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "dds/raw.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "process.h"
#include "recording/mcap_reader.h"
#include "recording/mcap_validate.h"
#include "rig/dataset.h"
#include "rig/features.h"
#include "cli/dataset_extract.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr double kNoiseM = 0.0005, kNoiseRad = 0.002;  // RigStack's default mocap noise

std::pair<std::string, int> Shell(const std::string& cmd) {
  std::string out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (f == nullptr) return {"", -1};
  std::array<char, 65536> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) out.append(buf.data(), n);
  const int status = ::pclose(f);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

std::string SourceDir() {
  const char* s = std::getenv("ROCKEX_SOURCE");
  return s ? s : ROCKEX_TEST_SOURCE_DIR;
}

TEST(CollectSystem, ThreeEpisodesGiveSixtyRowsMatchingGroundTruth) {
  const fs::path dir = fs::temp_directory_path() / ("pipeline_system_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string rig = "sys" + std::to_string(::getpid());
  const std::string rockex = test::BinPath("rockex");
  const std::string domain = std::to_string(test::TestDomain());
  std::vector<std::string> lines;
  {
    test::Process collect({rockex, "--domain", domain, "--rig", rig, "--log-level", "warn", "collect", "--spawn-rig",
                           "--sim-small", "--episodes", "3", "--steps", "20", "--out", dir.string(), "--seed", "5",
                           "--rocks", "train_small,train_large"});
    lines = collect.ReadAll(600s);
    const auto rc = collect.Wait(60s);
    std::string all;
    for (const auto& l : lines) all += l + "\n";
    ASSERT_EQ(rc, 0) << all;
  }
  int episode_lines = 0;
  bool summary_ok = false;
  for (const auto& l : lines) {
    if (l.rfind("episode ", 0) == 0) {
      ++episode_lines;
      EXPECT_NE(l.find("20/20 steps, 0 refusals"), std::string::npos) << l;
    }
    if (l.find("summary messages=") != std::string::npos) {
      summary_ok = l.find("dropped=0 lost=0") != std::string::npos;
      EXPECT_TRUE(summary_ok) << l;
    }
  }
  EXPECT_EQ(episode_lines, 3);
  EXPECT_TRUE(summary_ok) << "no recorder summary";

  // Files: one per episode (+ the rig's start-up episode 0), each complete.
  const auto files = cli::RecordingFiles(dir.string());
  ASSERT_GE(files.size(), 3u);
  int episode_files = 0;
  for (const auto& f : files) {
    const auto v = recording::Validate(f);
    EXPECT_TRUE(v.ok()) << f << ": " << (v.errors.empty() ? "" : v.errors.front());
    for (int e = 1; e <= 3; ++e) {
      if (f.find("_ep000" + std::to_string(e)) != std::string::npos) ++episode_files;
    }
  }
  EXPECT_EQ(episode_files, 3);

  // The npm reference reader decodes every message of every file.
  const std::string node_modules = SourceDir() + "/tests/js/node_modules/@mcap/core";
  if (Shell("command -v node").second == 0 && fs::exists(node_modules)) {
    for (const auto& f : files) {
      const auto [out, status] = Shell("node " + SourceDir() + "/tests/js/mcap_decode.mjs '" + f + "' 2>/dev/null");
      ASSERT_EQ(status, 0) << "mcap_decode.mjs failed on " << f;
      const uint64_t decoded = static_cast<uint64_t>(std::count(out.begin(), out.end(), '\n'));
      EXPECT_EQ(decoded, recording::McapReader(f).statistics().message_count) << f;
      EXPECT_NE(out.find("\"schema\":\"rockex::RockPose\""), std::string::npos);
    }
  } else {
    ADD_FAILURE() << "node or tests/js/node_modules missing: run `npm ci` in tests/js";
  }

  // rockex dataset: 60 rows.
  const std::string csv = (dir / "dataset.csv").string();
  const auto [ds_out, ds_rc] = Shell(rockex + " dataset --in " + dir.string() + " --out " + csv);
  ASSERT_EQ(ds_rc, 0) << ds_out;
  const rig::Dataset d = rig::ReadDataset(csv);
  ASSERT_EQ(d.size(), 60) << ds_out;
  ASSERT_TRUE(d.has_episodes());
  std::map<std::string, int> per_rock;
  for (const auto& r : d.rock_id) ++per_rock[r];
  EXPECT_EQ(per_rock["train_small"], 40);
  EXPECT_EQ(per_rock["train_large"], 20);

  // Against ground truth: rig_sim publishes GroundTruth every servo step, so
  // there is one stamped exactly at every step's start and end.
  const cli::ExtractResult x = cli::ExtractDataset(files);
  ASSERT_EQ(x.counts.rows, 60u);
  // A reset keeps the rig clock, so stamps repeat across episodes: key by both.
  std::map<std::pair<int64_t, int64_t>, rockex_GroundTruth> truth;
  for (const auto& f : files) {
    recording::McapReader reader(f);
    const recording::Channel* ch = reader.FindChannel("/" + rig + "/GroundTruth");
    ASSERT_NE(ch, nullptr);
    recording::ReadOptions ro;
    ro.topics = {ch->topic};
    reader.ForEachMessage(ro, [&](const recording::MessageView& m) {
      dds::Owned<rockex_GroundTruth> g;
      std::string why;
      ASSERT_TRUE(dds::DecodeCdr(m.data, g, &why)) << why;
      truth.emplace(std::make_pair(int64_t{g->episode}, g->stamp_ns), *g);  // plain data: no heap members
    });
  }
  // y is a difference of two noisy rock poses (the bucket is exact): 5 sigma.
  const double tol_m = 5 * std::sqrt(2.0) * kNoiseM, tol_rad = 5 * std::sqrt(2.0) * kNoiseRad;
  double max_err_m = 0, max_err_rad = 0, moved = 0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const int64_t ep = d.episode[static_cast<std::size_t>(i)];
    auto a = truth.find({ep, x.step_start_ns[static_cast<std::size_t>(i)]});
    auto b = truth.find({ep, x.step_end_ns[static_cast<std::size_t>(i)]});
    ASSERT_TRUE(a != truth.end() && b != truth.end()) << "no GroundTruth at step " << i;
    const auto& g0 = a->second;
    const auto& g1 = b->second;
    const double dx = (g1.rock_x_m - g1.bucket_x_m) - (g0.rock_x_m - g0.bucket_x_m);
    const double dz = (g1.rock_z_m - g1.bucket_z_m) - (g0.rock_z_m - g0.bucket_z_m);
    const double dth = rig::WrapAngle(g1.rock_theta_rad - g0.rock_theta_rad);
    EXPECT_NEAR(d.outputs(i, 0), dx, tol_m) << "row " << i;
    EXPECT_NEAR(d.outputs(i, 1), dz, tol_m) << "row " << i;
    EXPECT_NEAR(d.outputs(i, 2), dth, tol_rad) << "row " << i;
    EXPECT_NEAR(d.inputs(i, 0), g0.rock_x_m - g0.bucket_x_m, 5 * kNoiseM) << "row " << i;
    EXPECT_NEAR(d.inputs(i, 3), g0.bucket_theta_rad, 1e-9) << "row " << i;
    EXPECT_NEAR(d.inputs(i, 4), g0.rock_length_m, 1e-12) << "row " << i;
    max_err_m = std::max({max_err_m, std::abs(d.outputs(i, 0) - dx), std::abs(d.outputs(i, 1) - dz)});
    max_err_rad = std::max(max_err_rad, std::abs(d.outputs(i, 2) - dth));
    moved = std::max(moved, std::abs(dx));
  }
  std::printf("max |y - truth|: %.5f m, %.5f rad (tolerance %.5f m, %.5f rad); largest |dx_rb| %.4f m\n", max_err_m,
              max_err_rad, tol_m, tol_rad, moved);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
