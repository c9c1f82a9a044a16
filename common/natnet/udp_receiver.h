// Receives NatNet datagrams over UDP/IPv4 (POSIX sockets): binds a port,
// optionally joins a multicast group, waits with a timeout.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "natnet/frame.h"
#include "util/socket_fd.h"
#include "natnet/udp_sender.h"

namespace rockex::natnet {

struct UdpReceiverOptions {
  std::string bind_address = "0.0.0.0";        // dotted IPv4
  uint16_t port = kDefaultDataPort;             // 0: an ephemeral port (see local_port())
  std::string multicast_group;                  // empty: unicast only; else joined (SO_REUSEADDR set)
  std::string multicast_interface_address = "0.0.0.0";  // interface to join on (0.0.0.0: kernel's choice)
  std::size_t max_datagram_bytes = kMaxDatagramBytes;   // 1..kMaxDatagramBytes; larger ones are truncated
  int receive_buffer_bytes = 0;                 // SO_RCVBUF; 0 leaves the kernel default
};

// One received datagram. `bytes` points into the receiver's buffer and stays
// valid until the next Receive.
struct ReceivedDatagram {
  std::span<const uint8_t> bytes;
  std::size_t wire_bytes = 0;  // its size on the wire (> bytes.size() when truncated)
  bool truncated = false;      // larger than max_datagram_bytes; only the first part is in `bytes`
  uint32_t source_ip_be = 0;   // network byte order
  uint16_t source_port = 0;
};

class UdpReceiver {
 public:
  // Throws std::invalid_argument on bad options, std::system_error when the
  // socket cannot be created, bound or joined.
  explicit UdpReceiver(const UdpReceiverOptions& options);

  // The bound port (the ephemeral one when options.port was 0).
  uint16_t local_port() const { return local_port_; }

  // Waits up to `timeout` (0: poll) for one datagram. nullopt on timeout or
  // when interrupted by a signal; throws std::system_error on a socket error.
  std::optional<ReceivedDatagram> Receive(std::chrono::milliseconds timeout);

 private:
  util::SocketFd fd_;
  std::vector<uint8_t> buffer_;
  uint16_t local_port_ = 0;
};

}  // namespace rockex::natnet
