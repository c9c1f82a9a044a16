// The client end of the NatNet command channel over UDP: one socket that
// sends requests to Motive's command port (1510) and receives its replies.
// In unicast mode Motive streams the frames to this same socket (it answers
// the address the connect came from), so the bridge reads frames here too
// and keeps the stream alive with NAT_KEEPALIVE.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "natnet/command.h"
#include "natnet/udp_receiver.h"
#include "util/socket_fd.h"

namespace rockex::natnet {

struct CommandChannelOptions {
  std::string server_address = "127.0.0.1";   // Motive's host, dotted IPv4
  uint16_t server_port = kDefaultCommandPort;
  std::string local_address = "0.0.0.0";      // the interface to send from
  uint16_t local_port = 0;                    // 0: ephemeral
  int receive_buffer_bytes = 0;               // SO_RCVBUF (unicast frames arrive here); 0: default
};

class CommandChannel {
 public:
  // Throws std::invalid_argument on a bad address, std::system_error when the
  // socket cannot be created or bound.
  explicit CommandChannel(const CommandChannelOptions& options);

  uint16_t local_port() const { return local_port_; }
  // Sends one request (EncodeConnect, EncodeRequestModelDef, EncodeKeepAlive).
  // Returns false (and sets last_error()) when the send failed: UDP, no retry here.
  bool Send(std::span<const uint8_t> message);
  // Waits up to `timeout` for one datagram from the server's address (others
  // are dropped and counted). nullopt on timeout.
  std::optional<ReceivedDatagram> Receive(std::chrono::milliseconds timeout);

  uint64_t foreign_datagrams() const { return foreign_; }
  const std::string& last_error() const { return last_error_; }

 private:
  util::SocketFd fd_;
  uint32_t server_ip_be_ = 0;
  uint16_t server_port_ = 0;
  uint16_t local_port_ = 0;
  std::vector<uint8_t> buffer_;
  uint64_t foreign_ = 0;
  std::string last_error_;
};

}  // namespace rockex::natnet
