// Sends NatNet datagrams over UDP/IPv4 (POSIX sockets), unicast or to a
// multicast group, as a Motive server does on its data port.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "util/socket_fd.h"

namespace rockex::natnet {

inline constexpr uint16_t kDefaultDataPort = 1511;        // NatNet data channel
inline constexpr uint16_t kDefaultCommandPort = 1510;     // NatNet command channel
inline constexpr const char* kDefaultMulticastGroup = "239.255.42.99";  // Motive's default

struct UdpSenderOptions {
  std::string destination_address = "127.0.0.1";  // dotted IPv4, unicast or multicast (224/4)
  uint16_t destination_port = kDefaultDataPort;   // 1..65535
  // Multicast only: local interface address to send from (empty: kernel's
  // choice), hop limit, and whether local listeners get our own datagrams.
  std::string multicast_interface_address;
  int multicast_ttl = 1;                          // 0..255
  bool multicast_loopback = true;
};

class UdpSender {
 public:
  // Throws std::invalid_argument on a malformed address, port 0 or a TTL out
  // of range; std::system_error when the socket cannot be set up.
  explicit UdpSender(const UdpSenderOptions& options);

  // Sends one datagram. Throws std::invalid_argument when it is larger than
  // kMaxDatagramBytes, std::system_error when the kernel refuses it.
  void Send(std::span<const uint8_t> datagram);

  bool is_multicast() const { return multicast_; }

 private:
  util::SocketFd fd_;
  uint32_t destination_ip_be_ = 0;  // network byte order
  uint16_t destination_port_ = 0;
  bool multicast_ = false;
};

}  // namespace rockex::natnet
