// The UR backend and the driver core against the fake controller over real
// TCP sockets: a trajectory, a protective stop mid-move, a dropped
// connection, malformed packages, the controller's watchdog, and no target
// outside the workspace ever written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "fake_ur_controller.h"
#include "services/arm_driver/arm_driver_core.h"
#include "services/arm_driver/servo_loop.h"
#include "services/arm_driver/ur_config.h"
#include "services/arm_driver/ur_rtde_backend.h"

namespace rockex::arm_driver {
namespace {

using rockex::testing::FakeUrController;
using namespace std::chrono_literals;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string SourceDir() {
  const char* s = std::getenv("ROCKEX_SOURCE");
  return s ? s : ".";
}

// World = base frame, the TCP's frame = the world's at theta 0; the fake
// starts at base (0.5, 0, 0.3): planar (0.5, 0.3, 0).
UrConfig TestConfig(const FakeUrController& fake) {
  const std::string json = R"({
    "host": "127.0.0.1", "rtde_port": )" + std::to_string(fake.rtde_port()) +
                           R"(, "script_port": )" + std::to_string(fake.script_port()) + R"(,
    "send_program": true, "program": "services/arm_driver/ur/rockex_servo.script",
    "output_frequency_hz": 125, "register_offset": 24, "watchdog_cycles": 100,
    "lost_connection_s": 2.0, "reconnect_period_s": 0.05,
    "world_in_base": {"position_m": [0, 0, 0], "rotation_vector": [0, 0, 0]},
    "tcp_offset": [0, 0, 0.25, 0, 0, 0], "tool_rotation_at_zero": [0, 0, 0],
    "plane_tolerance_m": 0.01, "plane_tolerance_rad": 0.05,
    "workspace": {"x_m": [0.0, 1.0], "z_m": [0.0, 0.6], "theta_rad": [-1.0, 1.0]},
    "max_tcp_speed_mps": 0.5, "max_tcp_accel_mps2": 2.0
  })";
  return ParseUrConfig(json, SourceDir());
}

DriverConfig CoreConfig() {
  DriverConfig c;
  c.servo_dt_s = 0.008;
  c.workspace = Workspace{0.0, 1.0, 0.0, 0.6, -1.0, 1.0};
  // Wall-clock margins for a loaded test machine (the fake runs 4x faster
  // than real time, and a busy scheduler delays its cycles and our reads):
  // the stops these guard against are tested by injection, not by timing.
  c.feedback_stale_periods = 1250;
  c.max_tracking_error_m = 0.2;
  c.max_tracking_error_rad = 0.5;
  return c;
}

struct Rig {
  explicit Rig(DriverConfig core_config = CoreConfig())
      : config(TestConfig(fake)),
        backend(config, RenderProgram(ReadFile(config.program_path), config)),
        core(core_config),
        loop(core, backend, [](std::chrono::milliseconds t) { std::this_thread::sleep_for(t / 10); }) {}

  // Runs the servo loop until `done` or the deadline (wall time); collects snapshots.
  bool RunUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout = 5s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      loop.Step();
      for (auto& s : core.TakeStates()) states.push_back(s);
      if (done()) return true;
    }
    return done();
  }
  bool Ready() { return RunUntil([&] { return core.ready(); }); }

  SubmitResult Move(double dx, double dz, double dtheta, double duration_s) {
    Command c;
    c.command_id = ++id;
    c.writer = 1;
    c.kind = rig::CommandKind::kRelative;
    c.dx_m = dx;
    c.dz_m = dz;
    c.dtheta_rad = dtheta;
    c.duration_s = duration_s;
    c.issued_ns = core.state().stamp_ns;
    c.source = "test";
    return loop.Submit(c);
  }
  SubmitResult Clear() {
    Command c;
    c.command_id = ++id;
    c.writer = 1;
    c.kind = rig::CommandKind::kClearFault;
    c.issued_ns = core.state().stamp_ns;
    return loop.Submit(c);
  }
  bool Completed(uint64_t command) const { return core.state().last_completed_command_id >= command; }
  bool Holding() const { return core.state().mode == rig::BucketMode::kHolding; }

  FakeUrController fake;
  UrConfig config;
  UrRtdeBackend backend;
  ArmDriverCore core;
  ServoLoop loop;
  std::vector<DriverState> states;
  uint64_t id = 0;
};

TEST(UrRtdeBackend, RunsATrajectoryPacedByTheControllersDataPackages) {
  Rig rig;
  ASSERT_TRUE(rig.Ready());
  ASSERT_TRUE(rig.fake.WaitFor([](const auto& s) { return s.programs == 1; }, 5s));  // sent at connect
  EXPECT_EQ(rig.fake.snapshot().watchdog_cycles, 100);  // the rendered program's own value
  EXPECT_NEAR(rig.core.state().pose.x_m, 0.5, 1e-12);
  EXPECT_NEAR(rig.core.state().pose.z_m, 0.3, 1e-12);

  ASSERT_EQ(rig.Move(0.02, -0.01, 0.05, 1.0).outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Completed(1); })) << rig.core.state().reason;
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle) << rig.core.state().reason;
  // One servo period per setpoint: 1 s at 125 Hz, the fake one cycle behind.
  const auto snap = rig.fake.snapshot();
  EXPECT_GE(snap.targets.size(), 125u);
  EXPECT_NEAR(rig.core.state().pose.x_m, 0.52, 2e-4);
  EXPECT_NEAR(rig.core.state().pose.z_m, 0.29, 2e-4);
  EXPECT_NEAR(rig.core.state().pose.theta_rad, 0.05, 1e-3);
  // The last target in base coordinates: TCP at (0.52, 0, 0.29) turned by theta about -y.
  EXPECT_NEAR(snap.targets.back()[0], 0.52, 1e-9);
  EXPECT_NEAR(snap.targets.back()[1], 0.0, 1e-12);
  EXPECT_NEAR(snap.targets.back()[4], -0.05, 1e-9);
  // The stamps are the controller's clock on the rig clock: 8 ms per package.
  for (std::size_t i = 1; i < rig.states.size(); ++i) EXPECT_GE(rig.states[i].stamp_ns, rig.states[i - 1].stamp_ns);
  EXPECT_EQ(rig.backend.counters().connection_losses, 0u);
  EXPECT_TRUE(snap.last_error.empty()) << snap.last_error;
}

TEST(UrRtdeBackend, ProtectiveStopMidMoveHoldsUntilClearedAndRestartsTheProgram) {
  Rig rig;
  ASSERT_TRUE(rig.Ready());
  ASSERT_EQ(rig.Move(0.04, 0.0, 0.0, 2.0).outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.fake.snapshot().targets.size() >= 60; }));
  rig.fake.SetSafetyStatus(3);  // PROTECTIVE_STOP
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Holding(); })) << rig.core.state().reason;
  EXPECT_NE(rig.core.state().reason.find("PROTECTIVE_STOP"), std::string::npos) << rig.core.state().reason;
  EXPECT_EQ(rig.core.state().last_completed_command_id, 0u);
  const uint64_t written = rig.fake.snapshot().targets_in_mode1;
  EXPECT_EQ(rig.fake.snapshot().mode, 0);  // told to hold
  // Held: commands are refused until an explicit clear, and nothing more is sent.
  EXPECT_EQ(rig.Move(0.01, 0.0, 0.0, 1.0).outcome, SubmitOutcome::kRejected);
  rig.RunUntil([] { return false; }, 100ms);
  EXPECT_EQ(rig.fake.snapshot().targets_in_mode1, written);

  rig.fake.SetSafetyStatus(1);  // the operator unlocks the protective stop
  ASSERT_EQ(rig.Clear().outcome, SubmitOutcome::kAccepted);
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle);
  ASSERT_TRUE(rig.fake.WaitFor([](const auto& s) { return s.programs == 2 && s.program_running; }, 2s));
  ASSERT_EQ(rig.Move(0.01, 0.0, 0.0, 0.5).outcome, SubmitOutcome::kAccepted) << rig.core.state().reason;
  const uint64_t done = rig.id;
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Completed(done); })) << rig.core.state().reason;
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle) << rig.core.state().reason;
}

TEST(UrRtdeBackend, DroppedConnectionStopsReconnectsAndMovesAgainAfterAClear) {
  Rig rig;
  ASSERT_TRUE(rig.Ready());
  ASSERT_EQ(rig.Move(0.04, 0.0, 0.0, 2.0).outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.fake.snapshot().targets.size() >= 40; }));
  rig.fake.DropConnection();
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Holding(); })) << rig.core.state().reason;
  EXPECT_NE(rig.core.state().reason.find("lost connection"), std::string::npos) << rig.core.state().reason;
  // Reconnects by itself (same process), the fault stays latched until cleared.
  ASSERT_TRUE(rig.RunUntil([&] { return rig.fake.snapshot().connections >= 2 && rig.backend.connected(); }));
  EXPECT_TRUE(rig.Holding());
  EXPECT_EQ(rig.backend.counters().connection_losses, 1u);
  ASSERT_EQ(rig.Clear().outcome, SubmitOutcome::kAccepted);
  ASSERT_EQ(rig.Move(0.01, 0.0, 0.0, 0.5).outcome, SubmitOutcome::kAccepted) << rig.core.state().reason;
  const uint64_t done = rig.id;
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Completed(done); })) << rig.core.state().reason;
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle) << rig.core.state().reason;
}

TEST(UrRtdeBackend, AShortDataPackageIsSkippedAndABrokenHeaderReconnects) {
  Rig rig;
  ASSERT_TRUE(rig.Ready());
  ASSERT_EQ(rig.Move(0.02, 0.0, 0.0, 1.0).outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.fake.snapshot().targets.size() >= 30; }));
  rig.fake.SendMalformed(FakeUrController::Malformed::kWrongSize);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Completed(1); })) << rig.core.state().reason;
  EXPECT_EQ(rig.core.state().mode, rig::BucketMode::kIdle) << rig.core.state().reason;
  EXPECT_EQ(rig.backend.counters().malformed_packages, 1u);

  rig.fake.SendMalformed(FakeUrController::Malformed::kBadHeader);  // while idle
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Holding(); })) << rig.core.state().reason;
  EXPECT_NE(rig.core.state().reason.find("framing lost"), std::string::npos) << rig.core.state().reason;
  ASSERT_TRUE(rig.RunUntil([&] { return rig.backend.connected() && rig.fake.snapshot().connections >= 2; }));
  ASSERT_EQ(rig.Clear().outcome, SubmitOutcome::kAccepted);
  ASSERT_EQ(rig.Move(0.01, 0.0, 0.0, 0.5).outcome, SubmitOutcome::kAccepted) << rig.core.state().reason;
  const uint64_t done = rig.id;
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Completed(done); })) << rig.core.state().reason;
}

TEST(UrRtdeBackend, TheControllersWatchdogStopsAStalledDriver) {
  Rig rig;
  ASSERT_TRUE(rig.Ready());
  ASSERT_EQ(rig.Move(0.02, 0.0, 0.0, 1.0).outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.RunUntil([&] { return rig.fake.snapshot().targets.size() >= 20; }));
  // The driver stalls (no setpoints): the program's counter goes stale.
  ASSERT_TRUE(rig.fake.WaitFor([](const auto& s) { return s.status == 3; }, 2s));
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Holding(); })) << rig.core.state().reason;
  EXPECT_NE(rig.core.state().reason.find("watchdog expired"), std::string::npos) << rig.core.state().reason;
  ASSERT_EQ(rig.Clear().outcome, SubmitOutcome::kAccepted);
  ASSERT_TRUE(rig.fake.WaitFor([](const auto& s) { return s.status == 1; }, 2s));  // mode 0 unlatched it
}

TEST(UrRtdeBackend, NeverWritesATargetOutsideTheWorkspace) {
  // A driver whose own box is wider than the arm's (CheckAgainstDriver
  // refuses this at start; here the backend's guard is the last line).
  DriverConfig wide = CoreConfig();
  wide.workspace.x_max_m = 2.0;
  Rig rig(wide);
  ASSERT_TRUE(rig.Ready());
  // Towards x = 1.06: the last 6 cm are outside the arm's workspace.
  ASSERT_EQ(rig.Move(0.56, 0.0, 0.0, 4.0).outcome, SubmitOutcome::kAccepted) << rig.core.state().reason;
  ASSERT_TRUE(rig.RunUntil([&] { return rig.Holding(); }, 10s)) << rig.core.state().reason;
  EXPECT_NE(rig.core.state().reason.find("outside the workspace"), std::string::npos) << rig.core.state().reason;
  const auto snap = rig.fake.snapshot();
  ASSERT_FALSE(snap.targets.empty());
  for (const auto& t : snap.targets) ASSERT_LE(t[0], 1.0) << "a target outside the workspace reached the controller";
  EXPECT_GE(rig.backend.counters().refused_targets, 1u);
  EXPECT_GT(snap.targets.back()[0], 0.99);  // it did get to the edge
}

TEST(UrRtdeBackend, AnUnreachableControllerIsRetriedWithoutAFaultBeforeTheFirstConnection) {
  UrConfig config;
  config.host = "127.0.0.1";
  config.rtde_port = 1;  // nothing listens
  config.reconnect_period_s = 0.01;
  UrRtdeBackend backend(config, "");
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(backend.Receive(1ms).empty());
  EXPECT_FALSE(backend.connected());
  EXPECT_TRUE(backend.fault().empty());  // never connected: not ready, not a fault
  const auto events = backend.TakeEvents();
  ASSERT_EQ(events.size(), 1u);  // the same error once, not per attempt
  EXPECT_NE(events[0].find("cannot connect"), std::string::npos);
}

}  // namespace
}  // namespace rockex::arm_driver
