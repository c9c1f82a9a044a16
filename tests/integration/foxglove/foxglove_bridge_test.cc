// The Foxglove bridge on a live rig: rockex-rig_sim, rockex-arm_driver and
// rockex-mocap_bridge as processes over DDS, rockex-foxglove_bridge attached
// to them, and clients of the official Foxglove client library
// (tests/js/foxglove_client.mjs: @foxglove/ws-protocol over `ws`) decoding
// every channel with the schema it was advertised with. The test stands in
// for the estimator and optimizer (RockEstimate, ControllerState) so the
// whole scene is drawn without a trained model.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "dds/endpoint.h"
#include "dds/qos.h"
#include "dds/types.h"
#include "process.h"
#include "rig_harness.h"

namespace rockex::test {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string SourceDir() {
  const char* s = std::getenv("ROCKEX_SOURCE");
  return s ? s : ROCKEX_TEST_SOURCE_DIR;
}

std::string FindNode() {
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  for (std::string dir; std::getline(ss, dir, ':');) {
    const std::string candidate = dir + "/node";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return {};
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::min<double>(v.size() - 1, std::floor(q * (v.size() - 1) + 0.5)))];
}

// Stands in for the estimator and optimizer of one step: an estimate of the
// rock relative to the bucket and a decision to push along x.
struct FakeController {
  explicit FakeController(const std::string& rig)
      : p(TestDomain()),
        estimates(p, dds::RigPartition(rig), dds::profile::Status()),
        decisions(p, dds::RigPartition(rig), dds::profile::Status()) {}
  void Step(const rockex_BucketState& bucket, const rockex_RockPose& rock, uint32_t step) {
    rockex_RockEstimate e{};
    e.stamp_ns = bucket.stamp_ns;
    e.step = step;
    e.mean[0] = rock.x_m - bucket.x_m;
    e.mean[1] = rock.z_m - bucket.z_m;
    e.mean[2] = rock.theta_rad;
    e.mean[3] = bucket.theta_rad;
    e.mean[4] = 0.1;
    for (int i = 0; i < 5; ++i) e.covariance[i * 6] = 1e-5;
    e.nis = 1.0;
    e.updated = true;
    estimates.Write(e);
    rockex_ControllerState c{};
    c.stamp_ns = bucket.stamp_ns;
    c.stage = rockex_STAGE_ENGAGE;
    c.note = rockex_DECISION_CONTROLLER;
    c.step = step;
    c.phi_rad = 0.0;
    c.dl_m = 0.03;
    c.predicted_mean[0] = -0.005;
    for (double& v : c.predicted_variance) v = 1e-5;
    c.cost = 0.01;
    c.r_r_m = std::hypot(e.mean[0], e.mean[1]);
    decisions.Write(c);
  }
  dds::Participant p;
  dds::Writer<rockex_RockEstimate> estimates;
  dds::Writer<rockex_ControllerState> decisions;
};

TEST(FoxgloveBridge, OfficialClientsDecodeALiveRigAndStalledClientsStallNobody) {
  const std::string node = FindNode();
  if (node.empty()) GTEST_SKIP() << "node is not installed: the Foxglove client test cannot run";
  const std::string js_dir = SourceDir() + "/tests/js";
  ASSERT_TRUE(std::filesystem::exists(js_dir + "/node_modules/@foxglove/ws-protocol"))
      << "tests/js/node_modules missing: run `npm ci` in tests/js (deploy/setup.sh does)";

  const std::string rig = "foxtest-" + std::to_string(getpid());
  const std::string work = (std::filesystem::temp_directory_path() / ("rockex-" + rig)).string();
  std::filesystem::remove_all(work);
  RigProcesses rig_processes({rig, {"--small"}, true, {}, work, ""});

  // The recorder with the same derived scene (scene::SceneStream), checked
  // below with the reference MCAP readers.
  Process recorder({BinPath("rockex-recorder"), "--domain", std::to_string(TestDomain()), "--rig", rig, "--out",
                    work + "/recordings", "--rotate", "none", "--with-scene"},
                   {}, work + "/recorder.log");
  ASSERT_TRUE(recorder.WaitFor("recording", 30s)) << "recorder did not start; see " << work << "/recorder.log";

  RigClient client(rig);
  ASSERT_TRUE(client.Connect(30s)) << "rig did not come up; see " << work;
  const auto reset = client.Reset(1, "train_small", 7, 120s);
  ASSERT_TRUE(reset.ok) << reset.error;
  FakeController controller(rig);

  auto step = [&](uint32_t k, std::vector<double>& times) {
    const auto t0 = Clock::now();
    const auto done = client.Relative(k % 2 == 0 ? 0.02 : -0.02, 0.0, 0.0, 1.0, 60s);
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    ASSERT_TRUE(done) << "step " << k << " did not complete";
    client.DrainUntil([&] { return !client.poses.empty(); }, 5s);
    ASSERT_FALSE(client.poses.empty());
    controller.Step(*done, client.poses.back(), k);
  };
  // Step times of the rig without the bridge...
  std::vector<double> no_bridge, alone, with_clients;
  for (uint32_t k = 0; k < 3; ++k) step(k, no_bridge);

  // A small queue, so that the stalled clients' drops show within the test;
  // a small message limit for the oversized message; stuck clients closed
  // after kStallTimeoutS without a frame written.
  constexpr double kStallTimeoutS = 3.0;
  const std::string bridge_log = work + "/foxglove_bridge.log";
  Process bridge({BinPath("rockex-foxglove_bridge"), "--domain", std::to_string(TestDomain()), "--rig", rig, "--port",
                  "0", "--queue-depth", "64", "--stats-interval-s", "1", "--max-message-bytes", "65536",
                  "--stall-timeout-s", std::to_string(kStallTimeoutS)},
                 {}, bridge_log);
  const auto listening = bridge.WaitFor("listening", 20s);
  ASSERT_TRUE(listening) << "bridge did not start; see " << bridge_log;
  const std::string port = listening->substr(listening->rfind(':') + 1);
  ASSERT_TRUE(bridge.WaitFor("ready", 20s));

  ASSERT_TRUE(controller.decisions.WaitForReaders(2, 10s));  // the recorder's and the bridge's readers

  // ...with the bridge attached and no client...
  auto cpu = [&] {
    return std::array<double, 2>{ProcessCpuSeconds(bridge.pid()), ProcessCpuSeconds(rig_processes.rig_sim().pid())};
  };
  const auto cpu0 = cpu();
  for (uint32_t k = 3; k < 6; ++k) step(k, alone);
  const auto cpu1 = cpu();

  // ...and with 20 decoding clients and 2 that stop reading after 1 s.
  Process clients({node, js_dir + "/foxglove_client.mjs", "--url", "ws://127.0.0.1:" + port, "--rig", rig,
                   "--duration-s", "0", "--clients", "20", "--stall", "2", "--stall-after-s", "1",
                   "--oversize-bytes", "100000", "--dump", work + "/scene_dump.jsonl"},
                  {}, work + "/foxglove_client.log");
  std::this_thread::sleep_for(3s);  // connected, subscribed, the stalled ones stalled
  const auto cpu2 = cpu();
  const double node_cpu0 = ProcessCpuSeconds(clients.pid());
  // At least 6 steps; then on (back and forth) until the stalled clients'
  // queues overflow, which the bridge logs within its 1 s stats interval,
  // and both stalled clients have been closed for it.
  auto log_text = [&] {
    std::ifstream in(bridge_log);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::regex stalled_line("stalled: no frame written for ([0-9.]+) s");
  auto stalled_waits = [&] {
    std::vector<double> waits;
    const std::string text = log_text();
    for (std::sregex_iterator it(text.begin(), text.end(), stalled_line), end; it != end; ++it) {
      waits.push_back(std::stod((*it)[1].str()));
    }
    return waits;
  };
  auto drops_logged = [&] { return std::regex_search(log_text(), std::regex("dropped [1-9]")); };
  for (uint32_t k = 6; k < 12 || (k < 80 && (!drops_logged() || stalled_waits().size() < 2)); ++k) {
    step(k, with_clients);
  }
  const auto cpu3 = cpu();
  const double node_cpu1 = ProcessCpuSeconds(clients.pid());
  std::this_thread::sleep_for(1s);
  clients.Signal(SIGINT);
  const auto lines = clients.ReadAll(60s);
  const auto code = clients.Wait(10s);
  ASSERT_FALSE(lines.empty()) << "no summary from the client; see " << work << "/foxglove_client.log";
  const json summary = json::parse(lines.back(), nullptr, false);
  ASSERT_FALSE(summary.is_discarded()) << lines.back();
  EXPECT_EQ(code, std::optional<int>(0)) << summary.dump(1);
  EXPECT_TRUE(summary["ok"].get<bool>()) << summary["errors"].dump(1);

  // What the first (checking) client saw.
  const json& first = summary["clients"][0];
  for (const char* t : {"BucketState", "RockPose", "GroundTruth", "SoilProfile", "ArmSetpoint", "ArmFeedback",
                        "BucketCommand", "RockEstimate", "ControllerState", "scene", "tf"}) {
    const std::string topic = "/" + rig + "/" + t;
    EXPECT_GT(first["per_topic"].value(topic, 0), 0) << topic << " never arrived: " << first["per_topic"].dump();
  }
  for (const char* e : {"bucket", "rock", "soil", "prediction", "command", "stage"}) {
    EXPECT_NE(std::find(summary["scene_entities"].begin(), summary["scene_entities"].end(), e),
              summary["scene_entities"].end())
        << "no scene entity " << e << ": " << summary["scene_entities"].dump();
  }
  EXPECT_GT(summary["matched_bucket_transforms"].get<int>(), 0);
  EXPECT_GT(summary["matched_soil_profiles"].get<int>(), 0) << "the scene's soil is not rig_sim's profile";
  EXPECT_GE(summary["error_statuses"].get<int>(), 4);
  EXPECT_EQ(summary["oversize_statuses"].get<int>(), 1);  // and the client stayed (closed false below)
  EXPECT_GT(summary["time_frames"].get<int>(), 0);
  // Every decoding client got the stream; the stalled ones did not hold them up.
  int decoding = 0;
  for (const auto& c : summary["clients"]) {
    if (c["role"] == "decode") {
      ++decoding;
      EXPECT_GT(c["messages"].get<int>(), 100) << c.dump();
      EXPECT_EQ(c["decode_errors"].get<int>(), 0);
      EXPECT_EQ(c["schema_errors"].get<int>(), 0);
      EXPECT_FALSE(c["closed"].get<bool>());
    } else {
      EXPECT_GT(c["received_before_stall"].get<int>(), 0) << c.dump();
    }
  }
  EXPECT_EQ(decoding, 20);
  EXPECT_GT(summary["bucket_states_after_stall"].get<int>(), 20);
  // The arm driver reports at least every 0.2 s when idle, at servo rate when moving.
  EXPECT_LT(summary["max_bucket_gap_ms_after_stall"].get<double>(), 3000.0);

  // The bridge dropped for the stalled clients, said so, and exits cleanly.
  bridge.Signal(SIGINT);
  const auto bridge_out = bridge.ReadAll(20s);
  EXPECT_EQ(bridge.Wait(10s), std::optional<int>(0));
  uint64_t dropped = 0, stalled = 0;
  for (const auto& l : bridge_out) {
    if (l.rfind("summary", 0) != 0) continue;
    if (const auto at = l.find("dropped="); at != std::string::npos) dropped = std::stoull(l.substr(at + 8));
    if (const auto at = l.find("stalled="); at != std::string::npos) stalled = std::stoull(l.substr(at + 8));
  }
  // Both stuck clients closed once no frame could be written to them for the
  // timeout (the check runs every 0.25 s), the readers never.
  EXPECT_EQ(stalled, 2u);
  const auto waits = stalled_waits();
  EXPECT_EQ(waits.size(), 2u) << "see " << bridge_log;
  for (double w : waits) {
    EXPECT_GE(w, kStallTimeoutS);
    EXPECT_LT(w, kStallTimeoutS + 1.0);
  }
  EXPECT_GT(dropped, 0u) << "the stalled clients' queues never overflowed";
  EXPECT_TRUE(std::regex_search(log_text(), std::regex("dropped [1-9]|[1-9][0-9]* messages dropped")))
      << "no drop warning in " << bridge_log;
  // Where the time goes (CPU seconds per step): the bridge, rig_sim, and the
  // one node process that runs all 22 clients on the same 2 cores.
  const double n_alone = static_cast<double>(alone.size()), n_with = static_cast<double>(with_clients.size());
  std::printf("rig steps: %zu without the bridge p50 %.3f s max %.3f s; %zu with it, no client, p50 %.3f s max %.3f s; "
              "%zu with 22 clients p50 %.3f s max %.3f s\n"
              "cpu per step: bridge %.3f s alone, %.3f s with clients; rig_sim %.3f / %.3f s; clients (node) %.3f s\n"
              "bridge summary dropped=%llu; first client %d messages, %d bucket transforms matched\n",
              no_bridge.size(), Percentile(no_bridge, 0.5), Percentile(no_bridge, 1.0),
              alone.size(), Percentile(alone, 0.5), Percentile(alone, 1.0), with_clients.size(),
              Percentile(with_clients, 0.5), Percentile(with_clients, 1.0), (cpu1[0] - cpu0[0]) / n_alone, (cpu3[0] - cpu2[0]) / n_with,
              (cpu1[1] - cpu0[1]) / n_alone, (cpu3[1] - cpu2[1]) / n_with, (node_cpu1 - node_cpu0) / n_with,
              static_cast<unsigned long long>(dropped), first["messages"].get<int>(),
              summary["matched_bucket_transforms"].get<int>());
  // The recording carries the scene channels too, readable by @mcap/core.
  recorder.Signal(SIGINT);
  std::string mcap;
  for (const auto& l : recorder.ReadAll(30s)) {
    if (l.rfind("file ", 0) == 0) mcap = l.substr(5);
  }
  EXPECT_EQ(recorder.Wait(10s), std::optional<int>(0));
  ASSERT_FALSE(mcap.empty()) << "the recorder named no file";
  Process decoder({node, js_dir + "/mcap_decode.mjs", mcap}, {}, work + "/mcap_decode.log");
  int scenes = 0, transforms = 0, with_bucket = 0;
  for (const auto& l : decoder.ReadAll(120s)) {
    const json m = json::parse(l, nullptr, false);
    if (m.is_discarded()) continue;
    if (m["topic"] == "/" + rig + "/scene") {
      ++scenes;
      for (const auto& e : m["fields"]["entities"]) with_bucket += e["id"] == "bucket";
    }
    if (m["topic"] == "/" + rig + "/tf") ++transforms;
  }
  EXPECT_EQ(decoder.Wait(10s), std::optional<int>(0)) << "see " << work << "/mcap_decode.log";
  EXPECT_GT(scenes, 0);
  EXPECT_GT(transforms, 0);
  EXPECT_GT(with_bucket, 0);
  std::printf("recording %s: %d scene and %d transform messages\n", mcap.c_str(), scenes, transforms);

  RecordProperty("step_p50_no_bridge_s", std::to_string(Percentile(no_bridge, 0.5)));
  RecordProperty("step_p50_alone_s", std::to_string(Percentile(alone, 0.5)));
  RecordProperty("step_p50_with_clients_s", std::to_string(Percentile(with_clients, 0.5)));
  RecordProperty("bridge_dropped", std::to_string(dropped));
  rig_processes.Stop();
}

}  // namespace
}  // namespace rockex::test
