// A generated Motive for the NatNet tests (test helper, not part of the
// library): on 127.0.0.1, answers NAT_CONNECT with server info and
// NAT_REQUEST_MODELDEF with model definitions on its command socket and,
// once a client connected, streams frames with a bucket (id 2) and the rock
// (id 7) at a fixed pose: unicast to the client's address, as Motive does,
// or to a multicast group. Encoded with common/natnet's encoders, which the
// parser tests check byte for byte against the SDK's layout.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <arpa/inet.h>

#include <atomic>
#include <string>
#include <thread>

#include "natnet/command.h"
#include "natnet/frame_encoder.h"
#include "natnet/rigid_body_pose.h"

namespace rockex::mocap_bridge::testing {

inline natnet::ServerInfo Motive(natnet::NatNetVersion v, bool multicast = false) {
  natnet::ServerInfo info;
  info.application = "Motive";
  info.application_version = {3, 0, 1, 0};
  info.natnet = v;
  info.clock_frequency_hz = 10'000'000;
  info.data_port = 1511;
  info.multicast = multicast;
  info.multicast_group = {239, 255, 42, 99};
  return info;
}

inline natnet::ModelDefinitions Models() {
  natnet::ModelDefinitions d;
  d.rigid_bodies.push_back({"bucket", 2, -1, {}, 3});
  d.rigid_bodies.push_back({"rock", 7, -1, {0.0f, 0.01f, 0.0f}, 5});
  d.marker_sets = {"rock", "all"};
  d.cameras = 3;
  return d;
}

// The rock's planar pose in the frames (Motive Y-up).
inline natnet::PlanarPose RockPose() { return {0.3, 0.1, 0.2}; }

class GeneratedMotive {
 public:
  struct Options {
    natnet::NatNetVersion version{4, 1};
    std::string multicast_group;  // empty: unicast to the client
    uint16_t multicast_port = 0;
    bool rock_tracked = true;
  };
  explicit GeneratedMotive(natnet::NatNetVersion v) : GeneratedMotive(Options{v, "", 0, true}) {}
  explicit GeneratedMotive(Options o) : o_(std::move(o)) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    timeval tv{0, 2000};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    if (!o_.multicast_group.empty()) {
      in_addr loop{};
      loop.s_addr = htonl(INADDR_LOOPBACK);
      ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_IF, &loop, sizeof loop);
      const unsigned char on = 1;
      ::setsockopt(fd_, IPPROTO_IP, IP_MULTICAST_LOOP, &on, sizeof on);
    }
    thread_ = std::thread([this] { Run(); });
  }
  ~GeneratedMotive() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  uint16_t port() const { return port_; }
  int connects() const { return connects_; }
  int model_requests() const { return model_requests_; }

 private:
  void Run() {
    uint8_t buf[2048];
    sockaddr_in client{};
    bool have_client = false;
    uint32_t frame = 1;
    while (!stop_) {
      sockaddr_in from{};
      socklen_t len = sizeof from;
      const ssize_t n = ::recvfrom(fd_, buf, sizeof buf, 0, reinterpret_cast<sockaddr*>(&from), &len);
      if (n >= 4) {
        const uint16_t id = static_cast<uint16_t>(buf[0] | (buf[1] << 8));
        std::vector<uint8_t> reply;
        if (id == natnet::kMessageConnect) {
          ++connects_;
          reply = natnet::EncodeServerInfo(Motive(o_.version, !o_.multicast_group.empty()));
          client = from;
          have_client = true;
        } else if (id == natnet::kMessageRequestModelDef) {
          ++model_requests_;
          reply = natnet::EncodeModelDefinitions(Models(), o_.version);
        }
        if (!reply.empty()) ::sendto(fd_, reply.data(), reply.size(), 0, reinterpret_cast<sockaddr*>(&from), len);
      }
      if (!have_client) continue;
      natnet::Frame f;  // one frame per wake-up (about 2 ms)
      f.frame_number = frame++;
      f.timestamp_s = 1.0 + frame / 120.0;
      f.camera_mid_exposure_ticks = 10'000'000ull + frame * 83'333ull;
      f.transmit_ticks = f.camera_mid_exposure_ticks + 40'000;  // 4 ms of Motive latency
      f.rigid_bodies.push_back(natnet::ToRigidBody(2, natnet::PlanarPose{0, 0, 0}, natnet::Calibration::MotiveYUp()));
      f.rigid_bodies.push_back(
          natnet::ToRigidBody(7, RockPose(), natnet::Calibration::MotiveYUp(), o_.rock_tracked));
      const auto bytes = natnet::EncodeFrameOfData(f, o_.version);
      sockaddr_in to = client;
      if (!o_.multicast_group.empty()) {
        to.sin_addr.s_addr = ::inet_addr(o_.multicast_group.c_str());
        to.sin_port = htons(o_.multicast_port);
      }
      ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
    }
  }
  Options o_;
  int fd_ = -1;
  uint16_t port_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> connects_{0}, model_requests_{0};
};

}  // namespace rockex::mocap_bridge::testing
