// The NatNet command channel: server info and model definitions byte for
// byte and round trip for NatNet 3.1, 4.0 and 4.1; a generated Motive over
// real UDP (connect, server info, model definitions, a unicast stream of
// frames) with the bridge picking the rock by name; the bridge's silence
// diagnostics; and camera-exposure stamps on the rig clock.
#include <gtest/gtest.h>

#include <chrono>

#include "natnet/command.h"
#include "natnet/command_channel.h"
#include "natnet/frame_encoder.h"
#include "natnet/rigid_body_pose.h"
#include "services/mocap_bridge/bridge_core.h"
#include "unit/natnet/generated_motive.h"

namespace rockex::mocap_bridge {
namespace {

using natnet::NatNetVersion;
using std::chrono::milliseconds;

const NatNetVersion kVersions[] = {{3, 1}, {4, 0}, {4, 1}};

using testing::GeneratedMotive;
using testing::Models;
using testing::Motive;

TEST(NatNetCommand, ConnectRequestIsPingWithTheClientVersion) {
  const auto m = natnet::EncodeConnect(NatNetVersion{4, 1, 0, 0});
  ASSERT_EQ(m.size(), 4u + 270u);
  EXPECT_EQ(m[0], 0);  // NAT_CONNECT
  EXPECT_EQ(m[2] | (m[3] << 8), 270);
  EXPECT_EQ(std::string(m.begin() + 4, m.begin() + 8), "Ping");
  EXPECT_EQ(m[4 + 265], 4);
  EXPECT_EQ(m[4 + 266], 1);
  EXPECT_EQ(natnet::EncodeRequestModelDef(), (std::vector<uint8_t>{4, 0, 0, 0}));
  EXPECT_EQ(natnet::EncodeKeepAlive(), (std::vector<uint8_t>{10, 0, 0, 0}));
}

TEST(NatNetCommand, ServerInfoRoundTripsAndTheOldShortFormParses) {
  for (const NatNetVersion v : kVersions) {
    const auto bytes = natnet::EncodeServerInfo(Motive(v));
    EXPECT_EQ(bytes.size(), 4u + 256 + 4 + 4 + 8 + 2 + 1 + 4);
    natnet::ServerInfo back;
    ASSERT_TRUE(natnet::ParseServerInfo(bytes, back).ok());
    EXPECT_EQ(back, Motive(v));
  }
  // Without the connection details (what a 2.x-era sender writes): the version still parses.
  auto bytes = natnet::EncodeServerInfo(Motive({3, 1}));
  bytes.resize(4 + 264);
  bytes[2] = 8;  // payload 264 = 0x0108
  bytes[3] = 1;
  natnet::ServerInfo back;
  ASSERT_TRUE(natnet::ParseServerInfo(bytes, back).ok()) << natnet::ParseServerInfo(bytes, back).Describe();
  EXPECT_EQ(back.natnet, (NatNetVersion{3, 1}));
  EXPECT_EQ(back.clock_frequency_hz, 0u);
  bytes.resize(100);
  EXPECT_EQ(natnet::ParseServerInfo(bytes, back).code, natnet::ParseError::kTruncated);
}

TEST(NatNetCommand, ModelDefinitionsRoundTripForEveryVersion) {
  for (const NatNetVersion v : kVersions) {
    const auto bytes = natnet::EncodeModelDefinitions(Models(), v);
    natnet::ModelDefinitions back;
    const auto st = natnet::ParseModelDefinitions(bytes, v, back);
    ASSERT_TRUE(st.ok()) << natnet::ToString(v) << ": " << st.Describe();
    ASSERT_EQ(back.rigid_bodies.size(), 2u);
    EXPECT_EQ(back.rigid_bodies[1], Models().rigid_bodies[1]);
    EXPECT_EQ(back.marker_sets, Models().marker_sets);
    EXPECT_EQ(back.cameras, 3);
    EXPECT_TRUE(back.complete);
    ASSERT_NE(back.Find("rock"), nullptr);
    EXPECT_EQ(back.Find("rock")->id, 7);
    EXPECT_EQ(back.Find("Rock"), nullptr);  // names are exact, as in Motive
    // Decoded as another layout (4.0 marker names vs 3.1, 4.1 sizes) it must not pass silently.
    for (const NatNetVersion other : kVersions) {
      if (other == v) continue;
      natnet::ModelDefinitions wrong;
      const auto st2 = natnet::ParseModelDefinitions(bytes, other, wrong);
      EXPECT_TRUE(!st2.ok() || wrong.Find("rock") == nullptr || wrong.Find("rock")->id != 7 ||
                  wrong.rigid_bodies.size() != 2)
          << natnet::ToString(v) << " read as " << natnet::ToString(other);
    }
  }
}

TEST(NatNetCommand, UnknownTypesAreSkippedBySizeIn41AndStopOlderDecoding) {
  // A 4.1 dataset of type 3 (force plate) with 6 bytes of content, then the rock.
  std::vector<uint8_t> p;
  auto i32 = [&](int32_t x) {
    for (int k = 0; k < 4; ++k) p.push_back(static_cast<uint8_t>(static_cast<uint32_t>(x) >> (8 * k)));
  };
  const auto rock = natnet::EncodeModelDefinitions(natnet::ModelDefinitions{{{"rock", 7, -1, {}, 0}}, {}, 0, 0, 0, true},
                                                   NatNetVersion{4, 1});
  i32(2);
  i32(3);
  i32(6);
  for (int k = 0; k < 6; ++k) p.push_back(0xAB);
  p.insert(p.end(), rock.begin() + 8, rock.end());  // the rock's dataset (type, size, description)
  std::vector<uint8_t> d{5, 0, static_cast<uint8_t>(p.size()), static_cast<uint8_t>(p.size() >> 8)};
  d.insert(d.end(), p.begin(), p.end());
  natnet::ModelDefinitions back;
  ASSERT_TRUE(natnet::ParseModelDefinitions(d, NatNetVersion{4, 1}, back).ok());
  EXPECT_EQ(back.skipped, 1);
  ASSERT_NE(back.Find("rock"), nullptr);
  // The same type before 4.1: no size to skip by, the decoding stops, keeping what came before.
  natnet::ModelDefinitions old;
  std::vector<uint8_t> q{5, 0, 8, 0};
  const int32_t two = 1, three = 3;
  for (int32_t x : {two, three}) {
    for (int k = 0; k < 4; ++k) q.push_back(static_cast<uint8_t>(static_cast<uint32_t>(x) >> (8 * k)));
  }
  ASSERT_TRUE(natnet::ParseModelDefinitions(q, NatNetVersion{3, 1}, old).ok());
  EXPECT_FALSE(old.complete);
}

TEST(NatNetCommand, BridgeDetectsTheVersionAndFindsTheRockByNameOverUdp) {
  for (const NatNetVersion v : kVersions) {
    SCOPED_TRACE(natnet::ToString(v));
    GeneratedMotive motive(v);
    natnet::CommandChannelOptions co;
    co.server_address = "127.0.0.1";
    co.server_port = motive.port();
    co.local_address = "127.0.0.1";
    natnet::CommandChannel channel(co);
    BridgeConfig cfg;
    cfg.version = NatNetVersion{5, 0};  // configured wrong on purpose: the server info corrects it
    cfg.body_name = "rock";
    cfg.calibration = natnet::Calibration::MotiveYUp();
    BridgeCore core(cfg);
    ASSERT_TRUE(channel.Send(natnet::EncodeConnect(NatNetVersion{4, 1})));
    std::optional<rig::RockPose> pose;
    int poses = 0;
    bool asked_models = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (poses < 5 && std::chrono::steady_clock::now() < deadline) {
      auto d = channel.Receive(milliseconds(100));
      if (!d) continue;
      const auto id = natnet::MessageId(d->bytes);
      if (id == natnet::kMessageServerInfo) {
        natnet::ServerInfo info;
        ASSERT_TRUE(natnet::ParseServerInfo(d->bytes, info).ok());
        ASSERT_TRUE(core.OnServerInfo(info));
        if (!asked_models) {
          ASSERT_TRUE(channel.Send(natnet::EncodeRequestModelDef()));
        }
        asked_models = true;
      } else if (id == natnet::kMessageModelDef) {
        natnet::ModelDefinitions defs;
        ASSERT_TRUE(natnet::ParseModelDefinitions(d->bytes, core.version(), defs).ok());
        ASSERT_TRUE(core.OnModelDefinitions(defs));
      } else if (auto p = core.ProcessDatagram(d->bytes, d->wire_bytes); p && p->tracking_valid) {
        pose = p;
        ++poses;
      }
    }
    EXPECT_EQ(core.version(), v);
    ASSERT_EQ(core.body_id(), 7);
    ASSERT_EQ(poses, 5);
    EXPECT_EQ(pose->body_id, 7);
    EXPECT_NEAR(pose->x_m, 0.3, 1e-6);
    EXPECT_NEAR(pose->z_m, 0.1, 1e-6);
    EXPECT_NEAR(pose->theta_rad, 0.2, 1e-6);
    EXPECT_EQ(core.counters().other_errors, 0u);
    EXPECT_GT(core.counters().frames_body_unresolved + core.counters().poses, 0u);
  }
}

std::vector<uint8_t> FrameWith(NatNetVersion v, int32_t id, bool tracked) {
  natnet::Frame f;
  f.frame_number = 10;
  f.timestamp_s = 2.0;
  f.rigid_bodies.push_back(natnet::ToRigidBody(id, natnet::PlanarPose{0.1, 0.2, 0.0}, natnet::Calibration(), tracked));
  return natnet::EncodeFrameOfData(f, v);
}

TEST(NatNetCommand, SilenceIsDiagnosedInTheOrderAnOperatorChecks) {
  BridgeConfig cfg;
  cfg.version = NatNetVersion{4, 1};
  cfg.body_name = "rock";
  BridgeCore core(cfg);
  BridgeCounters mark = core.counters();
  EXPECT_EQ(core.Diagnose(mark), Silence::kNoPackets);
  core.ProcessDatagram(FrameWith({3, 1}, 7, true));  // a 3.1 stream read as 4.1
  EXPECT_EQ(core.Diagnose(mark), Silence::kOtherVersion);
  EXPECT_NE(core.Explain(Silence::kOtherVersion).find("NatNet 4.1"), std::string::npos);
  mark = core.counters();
  core.ProcessDatagram(FrameWith({4, 1}, 7, true));  // parses, but no model definitions yet
  EXPECT_EQ(core.Diagnose(mark), Silence::kBodyNotDefined);
  natnet::ModelDefinitions defs;
  defs.rigid_bodies.push_back({"stone", 7, -1, {}, 0});
  EXPECT_FALSE(core.OnModelDefinitions(defs));
  EXPECT_NE(core.Explain(Silence::kBodyNotDefined).find("rigid bodies: stone"), std::string::npos)
      << core.Explain(Silence::kBodyNotDefined);
  defs.rigid_bodies.push_back({"rock", 9, -1, {}, 0});
  EXPECT_TRUE(core.OnModelDefinitions(defs));
  mark = core.counters();
  core.ProcessDatagram(FrameWith({4, 1}, 7, true));  // id 9 is not streamed
  EXPECT_EQ(core.Diagnose(mark), Silence::kBodyNotInFrames);
  mark = core.counters();
  core.ProcessDatagram(FrameWith({4, 1}, 9, false));
  EXPECT_EQ(core.Diagnose(mark), Silence::kBodyNotTracked);
  mark = core.counters();
  core.ProcessDatagram(FrameWith({4, 1}, 9, true));
  EXPECT_EQ(core.Diagnose(mark), Silence::kNone);
}

TEST(NatNetCommand, CameraExposureStampsAreOnTheRigClock) {
  BridgeConfig cfg;
  cfg.version = NatNetVersion{4, 1};
  cfg.body_id = 3;
  cfg.timestamps = TimestampSource::kCameraExposure;
  BridgeCore core(cfg);
  core.OnServerInfo(Motive({4, 1}));  // 10 MHz camera clock
  // Motive's clock at 1 s, exposure 5 ms before transmit; received 2 ms after
  // transmit on the rig clock (1000 s), then a frame that took 7 ms.
  auto frame = [&](uint64_t mid_ticks, uint64_t tx_ticks) {
    natnet::Frame f;
    f.frame_number = static_cast<uint32_t>(mid_ticks / 1000);
    f.camera_mid_exposure_ticks = mid_ticks;
    f.transmit_ticks = tx_ticks;
    f.rigid_bodies.push_back(natnet::ToRigidBody(3, natnet::PlanarPose{}, natnet::Calibration(), true));
    return natnet::EncodeFrameOfData(f, NatNetVersion{4, 1});
  };
  const auto a = frame(9'950'000, 10'000'000);  // mid 0.995 s, transmit 1.000 s
  auto p = core.ProcessDatagram(a, a.size(), 1000'002'000'000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->stamp_ns, 1000'002'000'000 - 5'000'000);  // the exposure, 5 ms before the transmit
  const auto b = frame(10'950'000, 11'000'000);  // 100 ms later, delivered slower
  p = core.ProcessDatagram(b, b.size(), 1000'109'000'000);
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(p->stamp_ns, 1000'097'000'000);  // the fastest delivery sets the offset: 2 ms
}

}  // namespace
}  // namespace rockex::mocap_bridge
