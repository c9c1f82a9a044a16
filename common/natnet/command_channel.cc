// CommandChannel (command_channel.h).
#include "natnet/command_channel.h"

#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

namespace rockex::natnet {

using util::socket_detail::ParseIpv4;
using util::socket_detail::SystemError;

CommandChannel::CommandChannel(const CommandChannelOptions& o) : buffer_(kMaxDatagramBytes + 1) {
  server_ip_be_ = ParseIpv4(o.server_address, "NatNet server address");
  const uint32_t local = ParseIpv4(o.local_address, "NatNet local address");
  server_port_ = o.server_port;
  fd_ = util::SocketFd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd_.valid()) throw SystemError("NatNet command socket");
  if (o.receive_buffer_bytes > 0) {
    ::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &o.receive_buffer_bytes, sizeof o.receive_buffer_bytes);
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = local;
  a.sin_port = htons(o.local_port);
  if (::bind(fd_.get(), reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw SystemError("NatNet command socket bind");
  socklen_t len = sizeof a;
  ::getsockname(fd_.get(), reinterpret_cast<sockaddr*>(&a), &len);
  local_port_ = ntohs(a.sin_port);
}

bool CommandChannel::Send(std::span<const uint8_t> message) {
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_addr.s_addr = server_ip_be_;
  to.sin_port = htons(server_port_);
  const ssize_t n = ::sendto(fd_.get(), message.data(), message.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  if (n != static_cast<ssize_t>(message.size())) {
    last_error_ = std::string("NatNet command send: ") + std::strerror(errno);
    return false;
  }
  return true;
}

std::optional<ReceivedDatagram> CommandChannel::Receive(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    pollfd p{fd_.get(), POLLIN, 0};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    const int rc = ::poll(&p, 1, static_cast<int>(std::max<int64_t>(0, left.count())));
    if (rc == 0) return std::nullopt;
    if (rc < 0) {
      if (errno == EINTR) return std::nullopt;
      throw SystemError("NatNet command poll");
    }
    sockaddr_in from{};
    socklen_t len = sizeof from;
    const ssize_t n = ::recvfrom(fd_.get(), buffer_.data(), buffer_.size(), MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &len);
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) return std::nullopt;
      throw SystemError("NatNet command recvfrom");
    }
    if (from.sin_addr.s_addr != server_ip_be_) {
      ++foreign_;
      continue;
    }
    ReceivedDatagram d;
    d.wire_bytes = static_cast<std::size_t>(n);
    d.truncated = d.wire_bytes > kMaxDatagramBytes;
    d.bytes = std::span<const uint8_t>(buffer_.data(), std::min<std::size_t>(d.wire_bytes, kMaxDatagramBytes));
    d.source_ip_be = from.sin_addr.s_addr;
    d.source_port = ntohs(from.sin_port);
    return d;
  }
}

}  // namespace rockex::natnet
