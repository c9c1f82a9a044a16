// rockex-mocap_bridge against a generated Motive (unit/natnet/generated_motive.h):
// with --server it learns the NatNet version from the server info and the
// rock's id from the model definitions (--body-name), then publishes the
// rock's poses as RockPose; unicast (frames to the command socket) for
// NatNet 3.1, 4.0 and 4.1, multicast for 4.1; and names the cause when
// nothing usable arrives.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "natnet/calibration.h"
#include "process.h"
#include "unit/natnet/generated_motive.h"

namespace rockex {
namespace {

using namespace std::chrono_literals;
using mocap_bridge::testing::GeneratedMotive;
using Clock = std::chrono::steady_clock;
using test::BinPath;
using test::Process;
using test::TestDomain;

std::string Tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rockex-mocap-" + std::to_string(getpid()) + "-" + name)).string();
}

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The bridge's log, read once it is done with, and removed.
std::string TakeLog(const std::string& path) {
  std::string log = Slurp(path);
  std::filesystem::remove(path);
  return log;
}

// Runs the bridge against `motive`; returns the RockPoses taken within `timeout` (up to `want`).
std::vector<rockex_RockPose> RunBridge(GeneratedMotive& motive, const std::vector<std::string>& extra, const std::string& err,
                                 std::size_t want, std::chrono::milliseconds timeout, const std::string& rig,
                                 const std::string& body = "rock", const std::string& until_logged = "") {
  std::vector<std::string> argv{BinPath("rockex-mocap_bridge"), "--domain", std::to_string(TestDomain()), "--rig", rig,
                                "--server", "127.0.0.1", "--command-port", std::to_string(motive.port()),
                                "--interface", "127.0.0.1", "--body-name", body, "--silence-s", "0.3",
                                "--natnet-version", "5.0"};  // a wrong guess: the server info corrects it
  argv.insert(argv.end(), extra.begin(), extra.end());
  Process bridge(argv, {}, err);
  std::vector<rockex_RockPose> got;
  if (!bridge.WaitFor("listening ", 10s)) return got;
  dds::Participant p(TestDomain());
  dds::Reader<rockex_RockPose> reader(p, dds::RigPartition(rig), dds::profile::Sensor(4096));
  const auto deadline = Clock::now() + timeout;
  while (got.size() < want && Clock::now() < deadline) {
    reader.WaitForData(100ms);
    for (auto& s : reader.TakeValid(4096)) got.push_back(*s);
    if (!until_logged.empty() && Slurp(err).find(until_logged) != std::string::npos) break;
  }
  bridge.Signal(SIGTERM);
  bridge.Wait(10s);
  return got;
}

TEST(MocapMotive, UnicastFindsTheRockByNameForEveryVersion) {
  for (const natnet::NatNetVersion v : {natnet::NatNetVersion{3, 1}, {4, 0}, {4, 1}}) {
    SCOPED_TRACE(natnet::ToString(v));
    GeneratedMotive motive(v);
    const std::string err = Tmp("unicast.err");
    const auto got = RunBridge(motive, {}, err, 20, 15s, "itest-motive-" + std::to_string(getpid()));
    const std::string log = TakeLog(err);
    ASSERT_GE(got.size(), 20u) << log;
    const rockex_RockPose& last = got.back();
    EXPECT_EQ(last.body_id, 7);
    EXPECT_TRUE(last.tracking_valid);
    EXPECT_NEAR(last.x_m, mocap_bridge::testing::RockPose().x_m, 1e-6);
    EXPECT_NEAR(last.z_m, mocap_bridge::testing::RockPose().z_m, 1e-6);
    EXPECT_NEAR(last.theta_rad, mocap_bridge::testing::RockPose().theta_rad, 1e-6);
    EXPECT_NE(log.find("NatNet " + natnet::ToString(v)), std::string::npos) << log;
    EXPECT_NE(log.find("rigid body 'rock' is streaming id 7"), std::string::npos) << log;
    EXPECT_GE(motive.model_requests(), 1);
  }
}

TEST(MocapMotive, MulticastFramesWithCommandChannelReplies) {
  // A port inside the leased domain's own Cyclone block (7400 + 250 d),
  // above the few ports this test's participants use: no other test's.
  const uint16_t port = static_cast<uint16_t>(7400 + 250 * TestDomain() + 200);
  GeneratedMotive motive({natnet::NatNetVersion{4, 1}, "239.255.42.99", port});
  const std::string err = Tmp("multicast.err");
  const auto got = RunBridge(motive, {"--multicast-group", "239.255.42.99", "--port", std::to_string(port)}, err, 20, 15s,
                       "itest-motive-mc-" + std::to_string(getpid()));
  const std::string log = TakeLog(err);
  if (got.empty() && (log.find("multicast") != std::string::npos && log.find("error") != std::string::npos)) {
    GTEST_SKIP() << "multicast not available here: " << log;
  }
  ASSERT_GE(got.size(), 20u) << log;
  EXPECT_EQ(got.back().body_id, 7);
  EXPECT_TRUE(got.back().tracking_valid);
}

TEST(MocapMotive, SaysWhenTheBodyIsNotTracked) {
  GeneratedMotive motive({natnet::NatNetVersion{4, 1}, "", 0, /*rock_tracked=*/false});
  const std::string err = Tmp("untracked.err");
  const auto got = RunBridge(motive, {}, err, 1000000, 10s, "itest-motive-nt-" + std::to_string(getpid()), "rock",
                             "not tracked");
  const std::string log = TakeLog(err);
  EXPECT_NE(log.find("is in the frames but not tracked"), std::string::npos) << log;
  for (const auto& s : got) EXPECT_FALSE(s.tracking_valid);
}

TEST(MocapMotive, SaysWhenTheNamedBodyIsNotDefined) {
  GeneratedMotive motive(natnet::NatNetVersion{4, 0});
  const std::string err = Tmp("undefined.err");
  RunBridge(motive, {}, err, 1000000, 10s, "itest-motive-nd-" + std::to_string(getpid()), "boulder",
            "not in Motive's model definitions");
  const std::string log = TakeLog(err);
  EXPECT_NE(log.find("rigid body 'boulder' is not in Motive's model definitions (rigid bodies: bucket, rock)"),
            std::string::npos)
      << log;
}

// `rockex calibrate`: pairs from a known calibration come back as that
// calibration, in the file the bridge reads; bad input and a large residual
// are refused with their exit codes.
TEST(MocapMotive, CalibrateFitsPairsIntoTheBridgesCalibrationFile) {
  const natnet::Calibration truth(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitZ())) * natnet::Calibration::MotiveYUp().rotation(),
      Eigen::Vector3d(-0.4, 0.0, -0.1));
  const std::string pairs = Tmp("pairs.csv"), out = Tmp("calibration.txt");
  {
    std::ofstream f(pairs);
    f << "mocap_x,mocap_y,mocap_z,world_x,world_z\n";
    for (double x : {0.2, 0.5, 0.8}) {
      for (double z : {0.0, 0.3}) {
        const Eigen::Vector3d m = truth.PointToMocap(Eigen::Vector3d(x, 0.0, z));
        f << m.x() << "," << m.y() << "," << m.z() << "," << x << "," << z << "\n";
      }
    }
  }
  Process ok({BinPath("rockex"), "calibrate", pairs, "-o", out});
  EXPECT_EQ(ok.Wait(30s), 0);
  const natnet::Calibration fitted = natnet::LoadCalibrationFile(out);
  EXPECT_LT(fitted.rotation().angularDistance(truth.rotation()), 1e-5);
  EXPECT_LT((fitted.translation_m() - truth.translation_m()).norm(), 1e-5);

  std::ofstream(pairs, std::ios::app) << "0.5,0.5,0.5,0.5,0.1\n";  // one wrong pair: a large residual
  Process bad_fit({BinPath("rockex"), "calibrate", pairs});
  EXPECT_EQ(bad_fit.Wait(30s), 1);
  std::ofstream(pairs) << "x,y\n1,2\n";
  Process bad_csv({BinPath("rockex"), "calibrate", pairs});
  EXPECT_EQ(bad_csv.Wait(30s), 2);
  std::filesystem::remove(pairs);
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace rockex
