// BridgeCore end to end over real UDP on 127.0.0.1: the simulator side
// encodes rock poses as Motive would, the bridge side receives, parses,
// calibrates; plus lost tracking and the error counters.
#include "services/mocap_bridge/bridge_core.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "natnet/frame_encoder.h"
#include "natnet/rigid_body_pose.h"
#include "natnet/udp_receiver.h"
#include "natnet/udp_sender.h"

namespace rockex::mocap_bridge {
namespace {

using natnet::NatNetVersion;
using std::chrono::milliseconds;

natnet::Calibration RigCalibration() {
  // Motive Y-up, mocap origin 0.4 m behind and 0.1 m below the world origin.
  return natnet::Calibration(natnet::Calibration::MotiveYUp().rotation(), Eigen::Vector3d(-0.4, 0.0, -0.1));
}

struct Loopback {
  natnet::UdpReceiver receiver;
  natnet::UdpSender sender;

  explicit Loopback(std::size_t max_datagram_bytes = natnet::kMaxDatagramBytes)
      : receiver(Options(max_datagram_bytes)), sender(SenderOptions(receiver.local_port())) {}

  static natnet::UdpReceiverOptions Options(std::size_t max_bytes) {
    natnet::UdpReceiverOptions o;
    o.bind_address = "127.0.0.1";
    o.port = 0;
    o.max_datagram_bytes = max_bytes;
    return o;
  }
  static natnet::UdpSenderOptions SenderOptions(uint16_t port) {
    natnet::UdpSenderOptions o;
    o.destination_port = port;
    return o;
  }
  // Sends and feeds what arrives to `core`.
  std::optional<rig::RockPose> RoundTrip(BridgeCore& core, const std::vector<uint8_t>& datagram) {
    sender.Send(datagram);
    const auto got = receiver.Receive(milliseconds(2000));
    EXPECT_TRUE(got.has_value());
    if (!got) return std::nullopt;
    return core.ProcessDatagram(got->bytes, got->wire_bytes);
  }
};

natnet::Frame SimFrame(uint32_t frame_number, int64_t stamp_ns, const natnet::PlanarPose& rock, bool tracked,
                       const natnet::Calibration& calibration) {
  natnet::Frame f;
  f.frame_number = frame_number;
  f.timestamp_s = static_cast<double>(stamp_ns) * 1e-9;
  f.rigid_bodies.push_back(natnet::ToRigidBody(2, natnet::PlanarPose{0.0, 0.0, 0.0}, calibration));  // the bucket
  f.rigid_bodies.push_back(natnet::ToRigidBody(5, rock, calibration, tracked, 0.0007f, 0.05));
  return f;
}

BridgeConfig Config(NatNetVersion v) {
  BridgeConfig c;
  c.version = v;
  c.body_id = 5;
  c.calibration = RigCalibration();
  return c;
}

TEST(BridgeCore, SimulatedRockPosesComeBackOverUdpForEveryVersion) {
  for (const NatNetVersion v : {NatNetVersion{3, 0}, NatNetVersion{3, 1}, NatNetVersion{4, 0}, NatNetVersion{4, 1},
                                NatNetVersion{5, 0}}) {
    Loopback net;
    BridgeCore core(Config(v));
    for (uint32_t k = 1; k <= 20; ++k) {
      const natnet::PlanarPose rock{0.8 - 0.01 * k, -0.25 + 0.005 * k, -1.2 + 0.13 * k};
      const int64_t stamp_ns = 1'000'000'000LL * k + 123'456'789LL;
      const auto pose = net.RoundTrip(core, natnet::EncodeFrameOfData(SimFrame(k, stamp_ns, rock, true,
                                                                               RigCalibration()), v));
      ASSERT_TRUE(pose.has_value()) << natnet::ToString(v) << ": " << core.last_error().Describe();
      EXPECT_TRUE(pose->tracking_valid);
      EXPECT_EQ(pose->body_id, 5);
      EXPECT_EQ(pose->frame_number, k);
      EXPECT_EQ(pose->stamp_ns, stamp_ns);  // exact
      EXPECT_NEAR(pose->x_m, rock.x_m, 1e-6);
      EXPECT_NEAR(pose->z_m, rock.z_m, 1e-6);
      EXPECT_NEAR(pose->theta_rad, rock.theta_rad, 2e-6);
      EXPECT_NEAR(pose->mean_error_m, 0.0007, 1e-9);
    }
    EXPECT_EQ(core.counters().packets_ok, 20u);
    EXPECT_EQ(core.counters().datagrams, 20u);
    EXPECT_EQ(core.counters().frames_out_of_order, 0u);
  }
}

TEST(BridgeCore, LostTrackingKeepsTheLastGoodPose) {
  const NatNetVersion v{4, 1};
  Loopback net;
  BridgeCore core(Config(v));
  const natnet::Calibration cal = RigCalibration();

  // Before any good frame: lost, pose NaN.
  auto pose = net.RoundTrip(core, natnet::EncodeFrameOfData(SimFrame(1, 10, {0.5, 0.1, 0.3}, false, cal), v));
  ASSERT_TRUE(pose.has_value());
  EXPECT_FALSE(pose->tracking_valid);
  EXPECT_TRUE(std::isnan(pose->x_m));

  pose = net.RoundTrip(core, natnet::EncodeFrameOfData(SimFrame(2, 20, {0.5, 0.1, 0.3}, true, cal), v));
  ASSERT_TRUE(pose && pose->tracking_valid);

  // Tracking bit clear: pose is the last good one, frame number / stamp are this frame's.
  pose = net.RoundTrip(core, natnet::EncodeFrameOfData(SimFrame(3, 30, {9.0, 9.0, 1.0}, false, cal), v));
  ASSERT_TRUE(pose.has_value());
  EXPECT_FALSE(pose->tracking_valid);
  EXPECT_EQ(pose->frame_number, 3u);
  EXPECT_EQ(pose->stamp_ns, 30);
  EXPECT_NEAR(pose->x_m, 0.5, 1e-6);
  EXPECT_NEAR(pose->theta_rad, 0.3, 2e-6);

  // Body absent from the frame.
  natnet::Frame absent = SimFrame(4, 40, {0.0, 0.0, 0.0}, true, cal);
  absent.rigid_bodies.pop_back();
  pose = net.RoundTrip(core, natnet::EncodeFrameOfData(absent, v));
  ASSERT_TRUE(pose.has_value());
  EXPECT_FALSE(pose->tracking_valid);
  EXPECT_NEAR(pose->z_m, 0.1, 1e-6);

  // "Tracked" with a garbage quaternion: treated as lost.
  natnet::Frame bad = SimFrame(5, 50, {0.0, 0.0, 0.0}, true, cal);
  bad.rigid_bodies.back().orientation_xyzw = {0.0f, 0.0f, 0.0f, 0.0f};
  pose = net.RoundTrip(core, natnet::EncodeFrameOfData(bad, v));
  ASSERT_TRUE(pose.has_value());
  EXPECT_FALSE(pose->tracking_valid);
  EXPECT_NEAR(pose->x_m, 0.5, 1e-6);

  // Out-of-order frame number is counted (still delivered).
  pose = net.RoundTrip(core, natnet::EncodeFrameOfData(SimFrame(2, 60, {0.6, 0.1, 0.3}, true, cal), v));
  ASSERT_TRUE(pose && pose->tracking_valid);

  const BridgeCounters& c = core.counters();
  EXPECT_EQ(c.packets_ok, 6u);
  EXPECT_EQ(c.frames_not_tracked, 2u);
  EXPECT_EQ(c.frames_without_body, 1u);
  EXPECT_EQ(c.frames_invalid_pose, 1u);
  EXPECT_EQ(c.frames_out_of_order, 1u);
}

TEST(BridgeCore, CountsRejectedDatagramsByReason) {
  const NatNetVersion v{3, 1};
  Loopback net(200);  // receiver cuts anything above 200 bytes
  BridgeCore core(Config(v));
  const auto good = natnet::EncodeFrameOfData(SimFrame(1, 1, {0.1, 0.2, 0.3}, true, RigCalibration()), v);

  // Truncated in transit.
  EXPECT_FALSE(net.RoundTrip(core, std::vector<uint8_t>(good.begin(), good.end() - 10)).has_value());
  EXPECT_EQ(core.last_error().code, natnet::ParseError::kTruncated);
  EXPECT_FALSE(net.RoundTrip(core, std::vector<uint8_t>{7, 0}).has_value());
  // Larger than the receiver's buffer.
  natnet::Frame many = SimFrame(2, 2, {0.1, 0.2, 0.3}, true, RigCalibration());
  many.rigid_bodies.resize(10, many.rigid_bodies[0]);
  EXPECT_FALSE(net.RoundTrip(core, natnet::EncodeFrameOfData(many, v)).has_value());
  EXPECT_EQ(core.last_error().code, natnet::ParseError::kOversized);
  // Garbage count.
  std::vector<uint8_t> garbage = good;
  garbage[16] = 0xFF;  // rigid-body count byte 0 -> 255 bodies, not in 116 bytes
  EXPECT_FALSE(net.RoundTrip(core, garbage).has_value());
  EXPECT_EQ(core.last_error().code, natnet::ParseError::kOutOfData);
  // Another message type.
  std::vector<uint8_t> other = good;
  other[0] = 5;
  EXPECT_FALSE(net.RoundTrip(core, other).has_value());
  // And a good one still works afterwards.
  EXPECT_TRUE(net.RoundTrip(core, good).has_value());

  const BridgeCounters& c = core.counters();
  EXPECT_EQ(c.datagrams, 6u);
  EXPECT_EQ(c.packets_ok, 1u);
  EXPECT_EQ(c.truncated, 2u);
  EXPECT_EQ(c.oversized, 1u);
  EXPECT_EQ(c.other_errors, 2u);
  EXPECT_EQ(c.errors_by_reason[static_cast<std::size_t>(natnet::ParseError::kTruncated)], 1u);
  EXPECT_EQ(c.errors_by_reason[static_cast<std::size_t>(natnet::ParseError::kTooShort)], 1u);
  EXPECT_EQ(c.errors_by_reason[static_cast<std::size_t>(natnet::ParseError::kOutOfData)], 1u);
  EXPECT_EQ(c.errors_by_reason[static_cast<std::size_t>(natnet::ParseError::kNotFrameOfData)], 1u);
}

TEST(BridgeCore, RejectsBadConfig) {
  BridgeConfig c = Config(NatNetVersion{2, 9});
  EXPECT_THROW(BridgeCore{c}, std::invalid_argument);
  c = Config(NatNetVersion{4, 1});
  c.quaternion_norm_tolerance = 0.0;
  EXPECT_THROW(BridgeCore{c}, std::invalid_argument);
}

}  // namespace
}  // namespace rockex::mocap_bridge
