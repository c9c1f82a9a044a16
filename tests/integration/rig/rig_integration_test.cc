// The arm driver and the mocap bridge as real processes over DDS: commands
// complete at the exact commanded pose stamped at the end of the step,
// refusals carry their reasons, duplicates are ignored, a STOP mid-motion
// stops short; NatNet frames over UDP come out as RockPose samples within
// float precision with the right tracking flags, garbage in between is
// counted and never stops the stream; bad flags exit 2 with one line.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <thread>
#include <atomic>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "natnet/calibration.h"
#include "natnet/frame_encoder.h"
#include "natnet/rigid_body_pose.h"
#include "natnet/udp_sender.h"
#include "process.h"

namespace rockex::test {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::string Tmp(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rockex-rig-" + std::to_string(getpid()) + "-" + name)).string();
}

std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> out;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The optimizer's side of the arm driver: BucketCommand out, BucketState in.
class ArmClient {
 public:
  explicit ArmClient(const std::string& rig)
      : p_(TestDomain()),
        writer_(p_, dds::RigPartition(rig), dds::profile::Command()),
        reader_(p_, dds::RigPartition(rig), dds::profile::Sensor(1024)) {}

  bool Connect() { return writer_.WaitForReaders(1, 15s) && reader_.WaitForWriters(1, 15s); }

  void Send(uint64_t id, rockex_CommandKind kind, double a, double b, double c, double duration_s, int64_t issued_ns) {
    rockex_BucketCommand cmd{};
    cmd.command_id = id;
    cmd.kind = kind;
    cmd.dx_m = a;
    cmd.dz_m = b;
    cmd.dtheta_rad = c;
    cmd.duration_s = duration_s;
    cmd.issued_ns = issued_ns;
    dds::CopyString(cmd.source, "itest");
    writer_.Write(cmd);
  }

  // The first state satisfying `pred` (states are plain structs: bounded strings only).
  std::optional<rockex_BucketState> WaitFor(const std::function<bool(const rockex_BucketState&)>& pred,
                                            std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      reader_.WaitForData(50ms);
      for (auto& s : reader_.TakeValid(1024)) {
        seen_.push_back(*s);
        if (pred(*s)) return *s;
      }
    }
    return std::nullopt;
  }
  const std::vector<rockex_BucketState>& seen() const { return seen_; }

 private:
  dds::Participant p_;
  dds::Writer<rockex_BucketCommand> writer_;
  dds::Reader<rockex_BucketState> reader_;
  std::vector<rockex_BucketState> seen_;
};

std::vector<std::string> ArmDriver(const std::string& rig, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{BinPath("rockex-arm_driver"), "--backend", "loopback", "--domain",
                                std::to_string(TestDomain()), "--rig", rig, "--start-x", "0.5", "--start-z", "0.2",
                                "--start-theta", "0.1", "--idle-state-period-s", "0.2"};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

TEST(RigIntegration, ArmDriverLoopbackCompletesRejectsAndIgnoresDuplicates) {
  const std::string rig = "itest-arm-" + std::to_string(getpid());
  Process driver(ArmDriver(rig, {"--max-duration-s", "100"}));
  ArmClient arm(rig);
  ASSERT_TRUE(arm.Connect());
  auto s0 = arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_IDLE; }, 10s);
  ASSERT_TRUE(s0);
  EXPECT_EQ(s0->x_m, 0.5);
  EXPECT_EQ(s0->z_m, 0.2);
  EXPECT_EQ(s0->theta_rad, 0.1);
  EXPECT_EQ(s0->stamp_ns, 0);

  // (1) RELATIVE u_b = (0.02, -0.01, 0.05) over 1 s: done at start + u_b, stamped at the end of the step.
  arm.Send(1, rockex_COMMAND_RELATIVE, 0.02, -0.01, 0.05, 1.0, s0->stamp_ns);
  auto s1 = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 1; }, 10s);
  ASSERT_TRUE(s1);
  EXPECT_EQ(s1->mode, rockex_BUCKET_IDLE);
  EXPECT_NEAR(s1->x_m, 0.52, 1e-9);
  EXPECT_NEAR(s1->z_m, 0.19, 1e-9);
  EXPECT_NEAR(s1->theta_rad, 0.15, 1e-9);
  EXPECT_EQ(s1->stamp_ns, 1'000'000'000);
  EXPECT_EQ(s1->active_command_id, 0u);
  bool saw_moving = false;
  for (const auto& s : arm.seen()) saw_moving |= s.mode == rockex_BUCKET_MOVING && s.active_command_id == 1;
  EXPECT_TRUE(saw_moving);

  // (2) ABSOLUTE to (0.6, 0.3, 0) over 2 s: lands on the target exactly.
  arm.Send(2, rockex_COMMAND_ABSOLUTE, 0.6, 0.3, 0.0, 2.0, s1->stamp_ns);
  auto s2 = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 2; }, 10s);
  ASSERT_TRUE(s2);
  EXPECT_EQ(s2->x_m, 0.6);
  EXPECT_EQ(s2->z_m, 0.3);
  EXPECT_EQ(s2->theta_rad, 0.0);
  EXPECT_EQ(s2->stamp_ns, 3'000'000'000);

  // (3) Refusals, each with its reason.
  struct Bad {
    uint64_t id;
    double dx, duration_s;
    int64_t issued_ns;
    const char* needle;
  };
  const int64_t now = s2->stamp_ns;
  for (const Bad& b : {Bad{3, 5.0, 10.0, now, "outside workspace"}, Bad{4, 0.24, 1.0, now, "velocity limit"},
                       Bad{5, 0.01, 1.0, now - 10'000'000'000, "stale"}, Bad{6, NAN, 1.0, now, "non-finite"}}) {
    arm.Send(b.id, rockex_COMMAND_RELATIVE, b.dx, 0, 0, b.duration_s, b.issued_ns);
    auto r = arm.WaitFor([&](const auto& s) { return s.last_rejected_command_id == b.id; }, 10s);
    ASSERT_TRUE(r) << b.id;
    EXPECT_NE(std::string(r->reason).find(b.needle), std::string::npos) << b.id << ": " << r->reason;
    EXPECT_EQ(r->mode, rockex_BUCKET_IDLE);
    EXPECT_EQ(r->x_m, 0.6);  // nothing moved
  }

  // (4) A duplicate id is ignored: the next good command starts from (0.6, 0.3, 0), not from 0.9.
  arm.Send(2, rockex_COMMAND_ABSOLUTE, 0.9, 0.3, 0.0, 2.0, now);
  arm.Send(7, rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0, 1.0, now);
  auto s7 = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 7; }, 10s);
  ASSERT_TRUE(s7);
  EXPECT_NEAR(s7->x_m, 0.61, 1e-12);
  EXPECT_EQ(s7->last_rejected_command_id, 6u);

  // (5) Lock-step throughput with the loopback backend: a 100 s hold = 12500 setpoints.
  const auto t0 = Clock::now();
  arm.Send(8, rockex_COMMAND_RELATIVE, 0.0, 0.0, 0.0, 100.0, s7->stamp_ns);
  auto s8 = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 8; }, 30s);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(s8);
  EXPECT_EQ(s8->stamp_ns, s7->stamp_ns + 100'000'000'000);
  const double rate = 12500.0 / wall_s;
  std::cout << "lock-step loopback servo rate: " << rate << " setpoints/s (" << rate / 125.0
            << "x real time at 125 Hz)" << std::endl;
  RecordProperty("lockstep_setpoints_per_s", std::to_string(rate));

  driver.Signal(SIGTERM);
  EXPECT_EQ(driver.Wait(10s), 0);
}

TEST(RigIntegration, ArmDriverStopMidMotionStopsShortAndIdles) {
  const std::string rig = "itest-stop-" + std::to_string(getpid());
  Process driver(ArmDriver(rig, {"--loopback-realtime"}));
  ArmClient arm(rig);
  ASSERT_TRUE(arm.Connect());
  auto s0 = arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_IDLE; }, 10s);
  ASSERT_TRUE(s0);
  arm.Send(1, rockex_COMMAND_RELATIVE, 0.15, 0.0, 0.0, 1.0, s0->stamp_ns);
  auto moving = arm.WaitFor(
      [](const auto& s) { return s.mode == rockex_BUCKET_MOVING && s.x_m > 0.52; }, 10s);
  ASSERT_TRUE(moving);
  arm.Send(2, rockex_COMMAND_STOP, 0, 0, 0, 0, moving->stamp_ns);
  auto stopped = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 2; }, 10s);
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->mode, rockex_BUCKET_IDLE);
  EXPECT_GT(stopped->x_m, moving->x_m);
  EXPECT_LT(stopped->x_m, 0.65 - 1e-3);  // short of the commanded target
  EXPECT_NE(std::string(stopped->reason).find("stopped by command 2"), std::string::npos) << stopped->reason;
  driver.Signal(SIGINT);
  EXPECT_EQ(driver.Wait(10s), 0);
}

// A stand-in for rig_sim on the lock-step protocol (no physics): answers each
// ArmSetpoint with ArmFeedback at the setpoint pose, the clock advanced by dt_s;
// answers a pose query (seq 0) with the current pose. Can fault or go mute.
class FakeRigSim {
 public:
  enum class Behaviour { kNormal, kFault, kMute };
  FakeRigSim(const std::string& rig, double x, double z, double theta) : x_(x), z_(z), theta_(theta) {
    thread_ = std::thread([this, rig] { Loop(rig); });
  }
  ~FakeRigSim() {
    stop_ = true;
    thread_.join();
  }
  std::atomic<Behaviour> behaviour{Behaviour::kNormal};
  std::atomic<uint64_t> answered{0};

 private:
  void Loop(const std::string& rig) {
    dds::Participant p(TestDomain());
    dds::Reader<rockex_ArmSetpoint> in(p, dds::RigPartition(rig), dds::profile::Command());
    dds::Writer<rockex_ArmFeedback> out(p, dds::RigPartition(rig), dds::profile::Sensor(64));
    while (!stop_) {
      in.WaitForData(20ms);
      for (auto& sp : in.TakeValid()) {
        if (behaviour == Behaviour::kMute && sp->seq != 0) continue;
        rockex_ArmFeedback fb{};
        fb.seq = sp->seq;
        if (sp->seq != 0) {
          x_ = sp->x_m;
          z_ = sp->z_m;
          theta_ = sp->theta_rad;
          clock_ns_ += std::llround(sp->dt_s * 1e9);
        }
        fb.stamp_ns = clock_ns_;
        fb.x_m = x_;
        fb.z_m = z_;
        fb.theta_rad = theta_;
        fb.fault = behaviour == Behaviour::kFault && sp->seq != 0;
        if (fb.fault) dds::CopyString(fb.reason, "bucket hit the pit wall");
        out.Write(fb);
        ++answered;
      }
    }
  }
  std::atomic<bool> stop_{false};
  double x_, z_, theta_;
  int64_t clock_ns_ = 5'000'000'000;
  std::thread thread_;
};

TEST(RigIntegration, ArmDriverSimBackendLockStepOverDdsWithFaultAndStaleFeedback) {
  const std::string rig = "itest-sim-" + std::to_string(getpid());
  FakeRigSim sim(rig, 0.4, 0.3, 0.0);
  Process driver({BinPath("rockex-arm_driver"), "--backend", "sim", "--domain", std::to_string(TestDomain()), "--rig",
                  rig, "--feedback-stale-periods", "25", "--idle-state-period-s", "0.2"});
  ArmClient arm(rig);
  ASSERT_TRUE(arm.Connect());
  // The pose comes from the simulator's answer to the pose query.
  auto s0 = arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_IDLE; }, 10s);
  ASSERT_TRUE(s0);
  EXPECT_EQ(s0->x_m, 0.4);
  EXPECT_EQ(s0->stamp_ns, 5'000'000'000);
  // 10 s of motion = 1250 lock-step round trips over DDS.
  const auto t0 = Clock::now();
  arm.Send(1, rockex_COMMAND_RELATIVE, 0.1, -0.05, 0.2, 10.0, s0->stamp_ns);
  auto s1 = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 1; }, 30s);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_TRUE(s1);
  EXPECT_NEAR(s1->x_m, 0.5, 1e-9);
  EXPECT_NEAR(s1->z_m, 0.25, 1e-9);
  EXPECT_NEAR(s1->theta_rad, 0.2, 1e-9);
  EXPECT_EQ(s1->stamp_ns, 15'000'000'000);
  const double rate = 1250.0 / wall_s;
  std::cout << "lock-step over DDS (sim backend, zero-physics peer): " << rate << " setpoints/s ("
            << rate / 125.0 << "x real time at 125 Hz)" << std::endl;
  RecordProperty("lockstep_dds_setpoints_per_s", std::to_string(rate));

  // A fault in the feedback: stop and hold with the simulator's reason.
  sim.behaviour = FakeRigSim::Behaviour::kFault;
  arm.Send(2, rockex_COMMAND_RELATIVE, 0.05, 0.0, 0.0, 1.0, s1->stamp_ns);
  auto held = arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_HOLDING; }, 10s);
  ASSERT_TRUE(held);
  EXPECT_EQ(std::string(held->reason), "backend fault: bucket hit the pit wall");
  EXPECT_EQ(held->last_completed_command_id, 1u);
  arm.Send(3, rockex_COMMAND_RELATIVE, 0.01, 0.0, 0.0, 1.0, held->stamp_ns);
  auto refused = arm.WaitFor([](const auto& s) { return s.last_rejected_command_id == 3; }, 10s);
  ASSERT_TRUE(refused);
  EXPECT_NE(std::string(refused->reason).find("CLEAR_FAULT"), std::string::npos);
  sim.behaviour = FakeRigSim::Behaviour::kNormal;
  arm.Send(4, rockex_COMMAND_CLEAR_FAULT, 0, 0, 0, 0, refused->stamp_ns);
  auto cleared = arm.WaitFor([](const auto& s) { return s.last_completed_command_id == 4; }, 10s);
  ASSERT_TRUE(cleared);
  EXPECT_EQ(cleared->mode, rockex_BUCKET_IDLE);

  // The simulator goes silent mid-move: after 25 servo periods of wall time, stop and hold.
  arm.Send(5, rockex_COMMAND_RELATIVE, 0.05, 0.0, 0.0, 1.0, cleared->stamp_ns);
  ASSERT_TRUE(arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_MOVING; }, 10s));
  sim.behaviour = FakeRigSim::Behaviour::kMute;
  auto stale = arm.WaitFor([](const auto& s) { return s.mode == rockex_BUCKET_HOLDING; }, 10s);
  ASSERT_TRUE(stale);
  EXPECT_NE(std::string(stale->reason).find("arm feedback stale"), std::string::npos) << stale->reason;
  EXPECT_EQ(stale->last_completed_command_id, 4u);
  driver.Signal(SIGTERM);
  EXPECT_EQ(driver.Wait(10s), 0);
}

TEST(RigIntegration, MocapBridgePublishesPosesFlagsAndSurvivesGarbage) {
  const std::string rig = "itest-mocap-" + std::to_string(getpid());
  const std::string calib_path = Tmp("calib.txt");
  std::ofstream(calib_path) << "# test\npreset = motive_y_up\ntranslation_m = 0.1 0.2 -0.3\n";
  const natnet::Calibration calib = natnet::LoadCalibrationFile(calib_path);
  const std::string err = Tmp("bridge.err");
  Process bridge({BinPath("rockex-mocap_bridge"), "--domain", std::to_string(TestDomain()), "--rig", rig, "--port",
                  "0", "--bind-address", "127.0.0.1", "--body-id", "3", "--natnet-version", "4.1", "--calibration",
                  calib_path, "--stats-interval-s", "0.3"},
                 {}, err);
  auto listening = bridge.WaitFor("listening ", 10s);
  ASSERT_TRUE(listening);
  const int port = std::stoi(listening->substr(10));
  dds::Participant p(TestDomain());
  dds::Reader<rockex_RockPose> reader(p, dds::RigPartition(rig), dds::profile::Sensor(4096));
  ASSERT_TRUE(reader.WaitForWriters(1, 15s));
  natnet::UdpSenderOptions so;
  so.destination_address = "127.0.0.1";
  so.destination_port = static_cast<uint16_t>(port);
  natnet::UdpSender sender(so);
  const natnet::NatNetVersion v41{4, 1, 0, 0};

  struct Expect {
    uint32_t frame;
    bool valid;
    natnet::PlanarPose pose;
  };
  std::vector<Expect> expected;
  std::mt19937 rng(7);
  int garbage = 0;
  natnet::PlanarPose last_good{NAN, NAN, NAN};
  auto send_frame = [&](uint32_t i, int mode) {  // mode 0 tracked, 1 not tracked, 2 body absent
    const natnet::PlanarPose pose{0.5 + 0.001 * i, 0.1 + 0.0005 * i, -0.5 + 0.003 * i};
    natnet::Frame f;
    f.frame_number = i;
    f.timestamp_s = i / 120.0;
    f.rigid_bodies.push_back(natnet::ToRigidBody(mode == 2 ? 9 : 3, pose, calib, mode == 0, 0.0005f));
    sender.Send(natnet::EncodeFrameOfData(f, v41));
    if (mode == 0) last_good = natnet::ToPlanarPose(f.rigid_bodies[0], calib);
    expected.push_back({i, mode == 0, last_good});
    return natnet::EncodeFrameOfData(f, v41);
  };
  // Warm-up until the bridge's writer has matched our reader (a volatile
  // stream drops what is written before that).
  bool warm = false;
  uint32_t last_warm = 0;
  for (uint32_t i = 1; i <= 200 && !warm; ++i) {
    send_frame(i, 0);
    last_warm = i;
    warm = reader.WaitForData(20ms);
  }
  ASSERT_TRUE(warm);
  // Drain the warm-up: every frame up to the last one sent (in order).
  bool drained = false;
  for (const auto until = Clock::now() + 5s; !drained && Clock::now() < until;) {
    reader.WaitForData(100ms);
    for (auto& s : reader.TakeValid(4096)) drained |= s->frame_number == last_warm;
  }
  ASSERT_TRUE(drained) << "warm-up frame " << last_warm << " never arrived";
  expected.clear();
  for (uint32_t i = 201; i <= 500; ++i) {
    const int mode = (i % 50 >= 40 && i % 50 < 45) ? 1 : (i % 30 == 0 ? 2 : 0);
    const auto bytes = send_frame(i, mode);
    if (i % 7 == 0) {  // garbage between frames: random bytes, a truncated frame, a wrong message id
      std::vector<uint8_t> g;
      if (i % 3 == 0) {
        g.resize(1 + rng() % 200);
        for (auto& b : g) b = static_cast<uint8_t>(rng());
        g[0] = 0xff;
      } else if (i % 3 == 1) {
        g.assign(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
      } else {
        g = bytes;
        g[0] = 8;
      }
      sender.Send(g);
      ++garbage;
    }
    std::this_thread::sleep_for(200us);  // pacing, not synchronisation: a burst would overrun the socket buffer
  }
  std::vector<rockex_RockPose> got;
  const auto deadline = Clock::now() + 15s;
  while (got.size() < expected.size() && Clock::now() < deadline) {
    reader.WaitForData(100ms);
    for (auto& s : reader.TakeValid(4096)) got.push_back(*s);
  }
  if (got.size() != expected.size()) {
    for (std::size_t k = 0, j = 0; k < expected.size(); ++k) {
      if (j < got.size() && got[j].frame_number == expected[k].frame) {
        ++j;
      } else {
        ADD_FAILURE() << "missing frame " << expected[k].frame;
      }
    }
  }
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    const Expect& e = expected[k];
    SCOPED_TRACE("frame " + std::to_string(e.frame));
    EXPECT_EQ(got[k].frame_number, e.frame);
    EXPECT_EQ(got[k].body_id, 3);
    EXPECT_EQ(got[k].stamp_ns, std::llround(e.frame / 120.0 * 1e9));
    EXPECT_EQ(static_cast<bool>(got[k].tracking_valid), e.valid);
    EXPECT_NEAR(got[k].x_m, e.pose.x_m, 1e-12);  // the bridge's own float -> world path
    EXPECT_NEAR(got[k].z_m, e.pose.z_m, 1e-12);
    EXPECT_NEAR(got[k].theta_rad, e.pose.theta_rad, 1e-12);
    if (e.valid) {  // and the sender's pose within float precision
      EXPECT_NEAR(got[k].x_m, 0.5 + 0.001 * e.frame, 2e-6);
      EXPECT_NEAR(got[k].z_m, 0.1 + 0.0005 * e.frame, 2e-6);
      EXPECT_NEAR(got[k].theta_rad, -0.5 + 0.003 * e.frame, 2e-6);
      EXPECT_NEAR(got[k].mean_error_m, 0.0005, 1e-9);
    }
  }

  // End-to-end latency: one frame at a time, UDP send -> RockPose taken.
  std::vector<double> latency_us;
  for (uint32_t i = 1001; i <= 1200; ++i) {
    const auto t0 = Clock::now();
    send_frame(i, 0);
    bool seen = false;
    while (!seen && Clock::now() - t0 < 2s) {
      reader.WaitForData(100ms);
      for (auto& s : reader.TakeValid()) seen |= s->frame_number == i;
    }
    ASSERT_TRUE(seen) << i;
    latency_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  std::sort(latency_us.begin(), latency_us.end());
  std::cout << "mocap bridge UDP -> RockPose latency: median " << latency_us[100] << " us, p99 " << latency_us[198]
            << " us (200 frames)" << std::endl;
  RecordProperty("bridge_latency_median_us", std::to_string(latency_us[100]));

  // The bridge's interval report of the garbage (every 0.3 s) before it stops.
  auto reported = [&] {
    for (const auto& l : Lines(err)) {
      if (l.find("malformed datagrams in the last") != std::string::npos) return true;
    }
    return false;
  };
  for (const auto until = Clock::now() + 10s; !reported() && Clock::now() < until;) {
    std::this_thread::sleep_for(50ms);  // polls the log for the line, bounded
  }
  bridge.Signal(SIGTERM);
  EXPECT_EQ(bridge.Wait(10s), 0);
  const auto log = Lines(err);
  std::filesystem::remove(err);
  std::filesystem::remove(calib_path);
  int malformed_lines = 0, lost = 0, regained = 0;
  std::optional<int> total_malformed;
  const std::regex stopped(R"(stopped: datagrams (\d+) parsed (\d+) malformed (\d+))");
  for (const auto& l : log) {
    malformed_lines += l.find("malformed datagrams in the last") != std::string::npos;
    lost += l.find("tracking lost") != std::string::npos;
    regained += l.find("tracking regained") != std::string::npos;
    std::smatch m;
    if (std::regex_search(l, m, stopped)) total_malformed = std::stoi(m[3]);
  }
  ASSERT_TRUE(total_malformed.has_value());
  EXPECT_EQ(*total_malformed, garbage);
  EXPECT_GE(malformed_lines, 1);
  EXPECT_LT(malformed_lines, garbage);  // once per interval, not per packet
  // Lost at 10 blocks (untracked 40..44 per 50, absent every 30th), each followed by a regain.
  EXPECT_GE(lost, 6);
  EXPECT_EQ(lost, regained);
}

std::pair<int, std::vector<std::string>> RunBin(std::vector<std::string> argv) {
  const std::string err = Tmp("flags.err");
  std::filesystem::remove(err);
  Process proc(argv, {}, err);
  proc.ReadAll(20s);
  const int code = proc.Wait(20s).value_or(-1);
  auto lines = Lines(err);
  std::filesystem::remove(err);
  return {code, lines};
}

TEST(RigIntegration, BadFlagsGiveOneLineErrorAndExitCode2) {
  const std::string arm = BinPath("rockex-arm_driver"), bridge = BinPath("rockex-mocap_bridge");
  const std::string d = std::to_string(TestDomain());
  for (const auto& argv : std::vector<std::vector<std::string>>{
           {arm, "--backend", "ur5"},
           {arm, "--servo-hz", "0"},
           {arm, "--v-max", "-1"},
           {arm, "--backend", "loopback", "--domain", d, "--x-min", "5", "--x-max", "1"},
           {bridge, "--natnet-version", "2.0", "--domain", d, "--port", "0"},
           {bridge, "--calibration", "/no/such/file", "--domain", d, "--port", "0"},
           {bridge, "--port", "70000"},
           {bridge, "--bind-address", "not-an-ip", "--domain", d},
       }) {
    auto [code, lines] = RunBin(argv);
    std::string joined;
    for (auto& a : argv) joined += a + " ";
    EXPECT_EQ(code, 2) << joined;
    EXPECT_EQ(lines.size(), 1u) << joined << (lines.empty() ? "" : ": " + lines.front());
  }
}

}  // namespace
}  // namespace rockex::test
