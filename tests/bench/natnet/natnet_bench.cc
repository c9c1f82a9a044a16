// Throughput of the NatNet path: parse (per version, 1 and 10 rigid bodies),
// encode, bridge core end to end (parse + pick + calibrate), and UDP
// loopback (send + receive + bridge). Baseline in the same run: memcpy of the
// same datagram, so results can be read as ratios.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstring>
#include <vector>

#include "natnet/frame_encoder.h"
#include "natnet/frame_parser.h"
#include "natnet/rigid_body_pose.h"
#include "natnet/udp_receiver.h"
#include "natnet/udp_sender.h"
#include "services/mocap_bridge/bridge_core.h"

namespace {

using rockex::natnet::NatNetVersion;

const NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {5, 0}};

std::vector<uint8_t> Datagram(NatNetVersion v, int n_bodies) {
  const rockex::natnet::Calibration cal = rockex::natnet::Calibration::MotiveYUp();
  rockex::natnet::Frame f;
  f.frame_number = 77;
  f.timestamp_s = 12.5;
  for (int i = 0; i < n_bodies; ++i) {
    f.rigid_bodies.push_back(
        rockex::natnet::ToRigidBody(i + 1, rockex::natnet::PlanarPose{0.1 * i, 0.2, 0.3}, cal, true, 0.001f));
  }
  return rockex::natnet::EncodeFrameOfData(f, v);
}

NatNetVersion VersionArg(const benchmark::State& state) { return kVersions[state.range(0)]; }
void Label(benchmark::State& state) {
  state.SetLabel("v" + std::to_string(VersionArg(state).major) + "." + std::to_string(VersionArg(state).minor) +
                 " bodies=" + std::to_string(state.range(1)));
}

void BM_MemcpyBaseline(benchmark::State& state) {
  const auto d = Datagram(VersionArg(state), static_cast<int>(state.range(1)));
  std::vector<uint8_t> copy(d.size());
  for (auto _ : state) {
    std::memcpy(copy.data(), d.data(), d.size());
    benchmark::DoNotOptimize(copy.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  Label(state);
}

void BM_Parse(benchmark::State& state) {
  const NatNetVersion v = VersionArg(state);
  const auto d = Datagram(v, static_cast<int>(state.range(1)));
  rockex::natnet::Frame frame;
  for (auto _ : state) {
    const auto status = rockex::natnet::ParseFrameOfDataInto(d, v, frame);
    benchmark::DoNotOptimize(status);
    benchmark::DoNotOptimize(frame.rigid_bodies.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(d.size()));
  Label(state);
}

void BM_ParseAllocating(benchmark::State& state) {
  const NatNetVersion v = VersionArg(state);
  const auto d = Datagram(v, static_cast<int>(state.range(1)));
  for (auto _ : state) {
    auto result = rockex::natnet::ParseFrameOfData(d, v);
    benchmark::DoNotOptimize(result);
  }
  state.SetItemsProcessed(state.iterations());
  Label(state);
}

void BM_Encode(benchmark::State& state) {
  const NatNetVersion v = VersionArg(state);
  const auto d = Datagram(v, static_cast<int>(state.range(1)));
  const auto frame = rockex::natnet::ParseFrameOfData(d, v).value();
  std::vector<uint8_t> out;
  for (auto _ : state) {
    rockex::natnet::EncodeFrameOfDataInto(frame, v, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
  Label(state);
}

void BM_BridgeCore(benchmark::State& state) {
  const NatNetVersion v = VersionArg(state);
  const int n = static_cast<int>(state.range(1));
  const auto d = Datagram(v, n);
  rockex::mocap_bridge::BridgeConfig config;
  config.version = v;
  config.body_id = n;  // the last body: worst case for the linear search
  config.calibration = rockex::natnet::Calibration::MotiveYUp();
  rockex::mocap_bridge::BridgeCore core(config);
  for (auto _ : state) {
    auto pose = core.ProcessDatagram(d);
    benchmark::DoNotOptimize(pose);
  }
  if (core.counters().packets_ok != static_cast<uint64_t>(state.iterations())) state.SkipWithError("parse failed");
  state.SetItemsProcessed(state.iterations());
  Label(state);
}

void BM_UdpLoopbackBridge(benchmark::State& state) {
  const NatNetVersion v = VersionArg(state);
  const auto d = Datagram(v, static_cast<int>(state.range(1)));
  rockex::natnet::UdpReceiverOptions ro;
  ro.bind_address = "127.0.0.1";
  ro.port = 0;
  ro.receive_buffer_bytes = 1 << 20;
  rockex::natnet::UdpReceiver receiver(ro);
  rockex::natnet::UdpSenderOptions so;
  so.destination_port = receiver.local_port();
  rockex::natnet::UdpSender sender(so);
  rockex::mocap_bridge::BridgeConfig config;
  config.version = v;
  config.body_id = 1;
  rockex::mocap_bridge::BridgeCore core(config);
  for (auto _ : state) {
    sender.Send(d);
    const auto got = receiver.Receive(std::chrono::milliseconds(1000));
    if (!got) {
      state.SkipWithError("datagram lost on loopback");
      break;
    }
    auto pose = core.ProcessDatagram(got->bytes, got->wire_bytes);
    benchmark::DoNotOptimize(pose);
  }
  state.SetItemsProcessed(state.iterations());
  Label(state);
}

void VersionsAndBodies(benchmark::internal::Benchmark* b) {
  for (int v = 0; v < 5; ++v) {
    for (int n : {1, 10}) b->Args({v, n});
  }
}
void TypicalOnly(benchmark::internal::Benchmark* b) {
  b->Args({1, 1});   // 3.1, 1 body
  b->Args({3, 1});   // 4.1, 1 body
  b->Args({3, 10});  // 4.1, 10 bodies
}

BENCHMARK(BM_MemcpyBaseline)->Apply(TypicalOnly);
BENCHMARK(BM_Parse)->Apply(VersionsAndBodies);
BENCHMARK(BM_ParseAllocating)->Apply(TypicalOnly);
BENCHMARK(BM_Encode)->Apply(TypicalOnly);
BENCHMARK(BM_BridgeCore)->Apply(VersionsAndBodies);
BENCHMARK(BM_UdpLoopbackBridge)->Apply(TypicalOnly);

}  // namespace

BENCHMARK_MAIN();
