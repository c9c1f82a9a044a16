// rockex-mocap_bridge: OptiTrack NatNet frames (UDP) -> RockPose (DDS,
// partition rig/<rig>, profile::Sensor). The logic is BridgeCore; this file
// wires the UDP receiver and the DDS writer to it and logs what an operator
// wants to know: stream up/silent, tracking lost/regained, and malformed
// datagram counts once per interval (never per packet).
#include <arpa/inet.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <spdlog/spdlog.h>

#include "dds/endpoint.h"
#include "dds/rig_convert.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "natnet/calibration.h"
#include "natnet/udp_receiver.h"
#include "natnet/version.h"
#include "services/mocap_bridge/bridge_core.h"
#include "util/cli.h"
#include "util/logging.h"

namespace {
using namespace rockex;
using Clock = std::chrono::steady_clock;

struct Options {
  uint16_t port = natnet::kDefaultDataPort;
  std::string multicast_group;
  std::string interface_address = "0.0.0.0";
  std::string bind_address = "0.0.0.0";
  std::string natnet_version = "4.1";
  int32_t body_id = 1;
  std::string calibration_file;
  double stats_interval_s = 10.0;
  double silence_s = 2.0;
  int receive_buffer_bytes = 4 << 20;
};

// Thrown for flags that parse but cannot be used (exit code 2).
struct UsageError : std::invalid_argument, util::UsageErrorTag {
  using std::invalid_argument::invalid_argument;
};

std::string Ip(uint32_t ip_be, uint16_t port) {
  char buf[INET_ADDRSTRLEN] = "?";
  in_addr a{};
  a.s_addr = ip_be;
  inet_ntop(AF_INET, &a, buf, sizeof buf);
  return std::string(buf) + ":" + std::to_string(port);
}

uint64_t Malformed(const mocap_bridge::BridgeCounters& c) { return c.truncated + c.oversized + c.other_errors; }

int Run(const Options& o, const util::CommonOptions& common) {
  mocap_bridge::BridgeConfig cfg;
  try {
    cfg.version = natnet::ParseNatNetVersion(o.natnet_version);
    cfg.body_id = o.body_id;
    // Motive streams Y-up by default; rig_sim's default matches.
    cfg.calibration = o.calibration_file.empty() ? natnet::Calibration::MotiveYUp()
                                                 : natnet::LoadCalibrationFile(o.calibration_file);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::unique_ptr<mocap_bridge::BridgeCore> core;
  try {
    core = std::make_unique<mocap_bridge::BridgeCore>(cfg);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  natnet::UdpReceiverOptions ro;
  ro.bind_address = o.bind_address;
  ro.port = o.port;
  ro.multicast_group = o.multicast_group;
  ro.multicast_interface_address = o.interface_address;
  ro.receive_buffer_bytes = o.receive_buffer_bytes;
  std::unique_ptr<natnet::UdpReceiver> receiver;
  try {
    receiver = std::make_unique<natnet::UdpReceiver>(ro);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  dds::Participant p(common.domain, common.dds_config);
  dds::Writer<rockex_RockPose> writer(p, dds::RigPartition(common.rig), dds::profile::Sensor());
  // Say what is applied, not only where it came from: without --calibration
  // that is Motive's Y-up preset, not the identity.
  const auto& q = cfg.calibration.rotation();
  const auto& t = cfg.calibration.translation_m();
  spdlog::info("listening on {}:{}{}{} (NatNet {}), body id {}, calibration {}: rotation_wxyz {:.6g} {:.6g} {:.6g} "
               "{:.6g}, translation_m {:.6g} {:.6g} {:.6g}",
               o.bind_address, receiver->local_port(), o.multicast_group.empty() ? "" : ", multicast ",
               o.multicast_group, natnet::ToString(cfg.version), cfg.body_id,
               o.calibration_file.empty() ? "motive_y_up (default: world x = mocap x, z = mocap y, y = -mocap z)"
                                          : o.calibration_file,
               q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z());
  // The test harness and scripts wait for this line (the port is known now).
  std::printf("listening %u\n", static_cast<unsigned>(receiver->local_port()));
  std::fflush(stdout);

  const auto interval = std::chrono::duration<double>(o.stats_interval_s);
  const auto silence = std::chrono::duration<double>(o.silence_s);
  auto next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(interval);
  auto last_datagram = Clock::now();
  bool streaming = false, ever_tracked = false, tracked = false;
  uint64_t published = 0, write_errors = 0, socket_errors = 0;
  mocap_bridge::BridgeCounters reported{};
  uint64_t reported_published = 0;

  while (!dds::Shutdown::Requested()) {
    std::optional<natnet::ReceivedDatagram> d;
    try {
      d = receiver->Receive(std::chrono::milliseconds(100));
    } catch (const std::system_error& e) {
      if (socket_errors++ == 0) spdlog::error("receive failed: {} (further errors counted)", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const auto now = Clock::now();
    if (d) {
      last_datagram = now;
      if (!streaming) {
        streaming = true;
        spdlog::info("receiving datagrams from {}", Ip(d->source_ip_be, d->source_port));
      }
      const auto sample = core->ProcessDatagram(d->bytes, d->wire_bytes);
      if (sample) {
        rockex_RockPose rp{};
        dds::ToDds(*sample, rp);
        try {
          writer.Write(rp);
          ++published;
        } catch (const std::exception& e) {
          if (write_errors++ == 0) spdlog::error("RockPose write failed: {} (further errors counted)", e.what());
        }
        if (sample->tracking_valid != tracked || !ever_tracked) {
          if (sample->tracking_valid) {
            spdlog::info("body {} tracking {} (frame {})", cfg.body_id, ever_tracked ? "regained" : "acquired",
                         sample->frame_number);
            ever_tracked = true;
          } else if (ever_tracked) {
            spdlog::warn("body {} tracking lost (frame {})", cfg.body_id, sample->frame_number);
          }
          tracked = sample->tracking_valid;
        }
      }
    } else if (streaming && now - last_datagram > silence) {
      streaming = false;
      spdlog::warn("no datagrams for {:.1f} s", o.silence_s);
    }
    if (now >= next_stats) {
      next_stats = now + std::chrono::duration_cast<Clock::duration>(interval);
      const auto& c = core->counters();
      if (Malformed(c) > Malformed(reported)) {
        spdlog::warn("malformed datagrams in the last {:.0f} s: {} (truncated {}, oversized {}, other {}; total {}); "
                     "last: {}",
                     o.stats_interval_s, Malformed(c) - Malformed(reported), c.truncated - reported.truncated,
                     c.oversized - reported.oversized, c.other_errors - reported.other_errors, Malformed(c),
                     core->last_error().Describe());
      }
      spdlog::debug("stats: datagrams {} ok {} published {} (+{}) without body {} not tracked {} invalid pose {} "
                    "out of order {} write errors {} socket errors {}",
                    c.datagrams, c.packets_ok, published, published - reported_published, c.frames_without_body,
                    c.frames_not_tracked, c.frames_invalid_pose, c.frames_out_of_order, write_errors, socket_errors);
      reported = c;
      reported_published = published;
    }
  }
  const auto& c = core->counters();
  spdlog::info("stopped: datagrams {} parsed {} malformed {} published {} write errors {}", c.datagrams, c.packets_ok,
               Malformed(c), published, write_errors);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex mocap bridge: NatNet frames (UDP) -> RockPose (DDS)", "rockex-mocap_bridge"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  app.add_option("--port", o.port, "NatNet data port (UDP); 0: an ephemeral port (printed)")->capture_default_str();
  app.add_option("--multicast-group", o.multicast_group, "join this multicast group (Motive: 239.255.42.99); empty: unicast");
  app.add_option("--interface", o.interface_address, "local IPv4 address of the interface to join the group on")
      ->capture_default_str();
  app.add_option("--bind-address", o.bind_address, "local IPv4 address to bind")->capture_default_str();
  app.add_option("--natnet-version", o.natnet_version, "the Motive server's NatNet version (3.0 .. 5.x)")
      ->capture_default_str();
  app.add_option("--body-id", o.body_id, "streaming id of the rock's rigid body")->capture_default_str();
  app.add_option("--calibration", o.calibration_file, "mocap-to-world calibration file (natnet/calibration.h); "
                                                      "default: Motive Y-up (preset motive_y_up)");
  app.add_option("--stats-interval-s", o.stats_interval_s, "log counters every this many seconds")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--silence-s", o.silence_s, "warn once when no datagram arrived for this long")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--receive-buffer-bytes", o.receive_buffer_bytes, "SO_RCVBUF (0: kernel default)")
      ->check(util::NonNegative())
      ->capture_default_str();
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("mocap_bridge", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    std::cerr << "rockex-mocap_bridge: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
