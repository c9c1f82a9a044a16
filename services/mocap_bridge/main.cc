// rockex-mocap_bridge: OptiTrack NatNet frames (UDP) -> RockPose (DDS,
// partition rig/<rig>, profile::Sensor). The logic is BridgeCore; this file
// wires the UDP receiver and the DDS writer to it and logs what an operator
// wants to know: stream up/silent, tracking lost/regained, and malformed
// datagram counts once per interval (never per packet).
#include <arpa/inet.h>

#include <chrono>
#include <ctime>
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
#include "natnet/command.h"
#include "natnet/command_channel.h"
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
  std::string body_name;
  std::string server_address;   // Motive's host: enables the command channel
  uint16_t command_port = natnet::kDefaultCommandPort;
  std::string up_axis = "y";
  std::string timestamps = "frame";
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

// The rig clock of a real rig (rig/source_clock.h).
int64_t RealtimeNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int Run(const Options& o, const util::CommonOptions& common) {
  mocap_bridge::BridgeConfig cfg;
  try {
    cfg.version = natnet::ParseNatNetVersion(o.natnet_version);
    cfg.body_id = o.body_id;
    cfg.body_name = o.body_name;
    if (!o.body_name.empty() && o.server_address.empty()) {
      throw UsageError("--body-name needs the command channel (--server): names come from Motive's model definitions");
    }
    cfg.timestamps = o.timestamps == "camera" ? mocap_bridge::TimestampSource::kCameraExposure
                                              : mocap_bridge::TimestampSource::kFrame;
    // Motive streams Y-up by default; rig_sim's default matches. Z-up: the identity.
    cfg.calibration = !o.calibration_file.empty() ? natnet::LoadCalibrationFile(o.calibration_file)
                      : o.up_axis == "z"          ? natnet::Calibration::Identity()
                                                  : natnet::Calibration::MotiveYUp();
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
  std::unique_ptr<natnet::CommandChannel> channel;
  try {
    if (!o.server_address.empty()) {
      natnet::CommandChannelOptions co;
      co.server_address = o.server_address;
      co.server_port = o.command_port;
      co.local_address = o.interface_address;
      co.receive_buffer_bytes = o.receive_buffer_bytes;
      channel = std::make_unique<natnet::CommandChannel>(co);
    }
    // Unicast with a server: Motive streams to the command socket, no data socket.
    if (!channel || !o.multicast_group.empty()) receiver = std::make_unique<natnet::UdpReceiver>(ro);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  const uint16_t listen_port = receiver ? receiver->local_port() : channel->local_port();

  dds::Participant p(common.domain, common.dds_config);
  dds::Writer<rockex_RockPose> writer(p, dds::RigPartition(common.rig), dds::profile::Sensor());
  // Say what is applied, not only where it came from: without --calibration
  // that is Motive's Y-up preset, not the identity.
  const auto& q = cfg.calibration.rotation();
  const auto& t = cfg.calibration.translation_m();
  spdlog::info("listening on {}:{}{}{} (NatNet {}), body id {}, calibration {}: rotation_wxyz {:.6g} {:.6g} {:.6g} "
               "{:.6g}, translation_m {:.6g} {:.6g} {:.6g}",
               o.bind_address, listen_port, o.multicast_group.empty() ? "" : ", multicast ",
               o.multicast_group, natnet::ToString(cfg.version),
               cfg.body_name.empty() ? std::to_string(cfg.body_id) : "'" + cfg.body_name + "'",
               o.calibration_file.empty() ? "motive_y_up (default: world x = mocap x, z = mocap y, y = -mocap z)"
                                          : o.calibration_file,
               q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z());
  // The test harness and scripts wait for this line (the port is known now).
  std::printf("listening %u\n", static_cast<unsigned>(listen_port));
  std::fflush(stdout);

  const auto interval = std::chrono::duration<double>(o.stats_interval_s);
  const auto silence = std::chrono::duration<double>(o.silence_s);
  auto next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(interval);
  auto last_datagram = Clock::now();
  bool streaming = false, ever_tracked = false, tracked = false;
  uint64_t published = 0, write_errors = 0, socket_errors = 0;
  mocap_bridge::BridgeCounters reported{};
  uint64_t reported_published = 0;

  // The command channel: server info (the NatNet version), then the model
  // definitions (body names), refreshed every 10 s; unicast keep-alive every 1 s.
  Clock::time_point next_connect{}, next_models{}, next_keepalive{},
      next_diagnosis = Clock::now() + std::chrono::duration_cast<Clock::duration>(silence);
  mocap_bridge::BridgeCounters diagnosed = core->counters();
  mocap_bridge::Silence last_silence = mocap_bridge::Silence::kNone;
  auto command_channel = [&](Clock::time_point now) {
    if (!channel) return;
    if (!core->server_info() && now >= next_connect) {
      channel->Send(natnet::EncodeConnect(natnet::NatNetVersion{4, 1, 0, 0}));
      next_connect = now + std::chrono::seconds(1);
    }
    if (core->server_info() && now >= next_models) {
      channel->Send(natnet::EncodeRequestModelDef());
      next_models = now + std::chrono::seconds(core->body_id() || cfg.body_name.empty() ? 10 : 1);
    }
    if (o.multicast_group.empty() && core->server_info() && now >= next_keepalive) {
      channel->Send(natnet::EncodeKeepAlive());
      next_keepalive = now + std::chrono::seconds(1);
    }
  };
  // A command-channel reply; false for a frame (unicast), which the caller processes.
  auto on_reply = [&](const natnet::ReceivedDatagram& d) {
    const auto id = natnet::MessageId(d.bytes);
    if (id == natnet::kMessageServerInfo) {
      natnet::ServerInfo info;
      if (auto st = natnet::ParseServerInfo(d.bytes, info); !st.ok()) {
        spdlog::warn("malformed server info: {}", st.Describe());
      } else if (!core->server_info() || !(info == *core->server_info())) {
        const bool ok = core->OnServerInfo(info);
        spdlog::log(ok ? spdlog::level::info : spdlog::level::err,
                    "server {} {}.{}.{}.{}: NatNet {}{}, camera clock {} Hz, {} on data port {}", info.application,
                    info.application_version[0], info.application_version[1], info.application_version[2],
                    info.application_version[3], natnet::ToString(info.natnet), ok ? "" : " (not supported)",
                    info.clock_frequency_hz, info.multicast ? "multicast" : "unicast", info.data_port);
        if (info.multicast != !o.multicast_group.empty()) {
          spdlog::warn("Motive streams {} but we listen {}: set Motive's transmission type or --multicast-group",
                       info.multicast ? "multicast" : "unicast", o.multicast_group.empty() ? "unicast" : "multicast");
        }
      }
      return true;
    }
    if (id == natnet::kMessageModelDef) {
      natnet::ModelDefinitions defs;
      if (auto st = natnet::ParseModelDefinitions(d.bytes, core->version(), defs); !st.ok()) {
        spdlog::warn("malformed model definitions: {}", st.Describe());
      } else {
        const auto before = core->body_id();
        const bool found = core->OnModelDefinitions(defs);
        if (!cfg.body_name.empty()) {
          if (found && before != core->body_id()) {
            spdlog::info("rigid body '{}' is streaming id {} ({} rigid bodies defined)", cfg.body_name,
                         *core->body_id(), defs.rigid_bodies.size());
          } else if (!found && last_silence != mocap_bridge::Silence::kBodyNotDefined) {
            spdlog::warn("{}", core->Explain(mocap_bridge::Silence::kBodyNotDefined));
            last_silence = mocap_bridge::Silence::kBodyNotDefined;
          }
        }
      }
      return true;
    }
    return id != natnet::kMessageFrameOfData;  // other replies (unrecognized request, ...) are not frames
  };

  while (!dds::Shutdown::Requested()) {
    std::optional<natnet::ReceivedDatagram> d;
    try {
      command_channel(Clock::now());
      if (receiver) {
        d = receiver->Receive(std::chrono::milliseconds(channel ? 20 : 100));
        if (channel) {
          // Replies are rare: poll them between frames.
          while (auto r = channel->Receive(std::chrono::milliseconds(0))) on_reply(*r);
        }
      } else {
        d = channel->Receive(std::chrono::milliseconds(100));
        if (d && on_reply(*d)) d.reset();
      }
    } catch (const std::system_error& e) {
      if (socket_errors++ == 0) spdlog::error("receive failed: {} (further errors counted)", e.what());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    const auto now = Clock::now();
    if (now >= next_diagnosis) {
      next_diagnosis = now + std::chrono::duration_cast<Clock::duration>(silence);
      const mocap_bridge::Silence why = core->Diagnose(diagnosed);
      if (why != last_silence) {
        if (why == mocap_bridge::Silence::kNone) {
          spdlog::info("poses arrive again");
        } else {
          spdlog::warn("no pose for {:.1f} s: {}", o.silence_s, core->Explain(why));
        }
        last_silence = why;
      }
      diagnosed = core->counters();
    }
    if (d) {
      last_datagram = now;
      if (!streaming) {
        streaming = true;
        spdlog::info("receiving datagrams from {}", Ip(d->source_ip_be, d->source_port));
      }
      const auto sample = core->ProcessDatagram(d->bytes, d->wire_bytes, RealtimeNs());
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
            spdlog::info("body {} tracking {} (frame {})", sample->body_id, ever_tracked ? "regained" : "acquired",
                         sample->frame_number);
            ever_tracked = true;
          } else if (ever_tracked) {
            spdlog::warn("body {} tracking lost (frame {})", sample->body_id, sample->frame_number);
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
  app.add_option("--body-name", o.body_name, "the rock's rigid body name in Motive (needs --server; replaces --body-id)");
  app.add_option("--server", o.server_address,
                 "Motive's IPv4 address: use the command channel (server info: the NatNet version is detected; "
                 "model definitions: --body-name). Unicast without --multicast-group");
  app.add_option("--command-port", o.command_port, "Motive's command port")->capture_default_str();
  app.add_option("--up-axis", o.up_axis, "Motive's up axis when no --calibration is given: y (Motive's default) | z")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  app.add_option("--timestamps", o.timestamps,
                 "frame: the frame's timestamp is the rig clock (rig_sim) | camera: Motive's mid-exposure time put on "
                 "this host's clock (a real rig)")
      ->check(CLI::IsMember({"frame", "camera"}))
      ->capture_default_str();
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
