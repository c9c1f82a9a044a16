// UDP/IPv4 receiver (POSIX).
#include "natnet/udp_receiver.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <stdexcept>
#include <system_error>

namespace rockex::natnet {
using util::socket_detail::ParseIpv4;
using util::socket_detail::SystemError;

UdpReceiver::UdpReceiver(const UdpReceiverOptions& options) {
  const uint32_t bind_ip = ParseIpv4(options.bind_address, "UdpReceiver bind address");
  if (options.max_datagram_bytes == 0 || options.max_datagram_bytes > kMaxDatagramBytes) {
    throw std::invalid_argument("UdpReceiver: max_datagram_bytes must be 1..65507");
  }
  if (options.receive_buffer_bytes < 0) throw std::invalid_argument("UdpReceiver: receive_buffer_bytes < 0");
  uint32_t group_ip = 0;
  uint32_t iface_ip = 0;
  const bool multicast = !options.multicast_group.empty();
  if (multicast) {
    group_ip = ParseIpv4(options.multicast_group, "UdpReceiver multicast group");
    if (!IN_MULTICAST(ntohl(group_ip))) {
      throw std::invalid_argument("UdpReceiver: '" + options.multicast_group + "' is not a multicast address");
    }
    iface_ip = ParseIpv4(options.multicast_interface_address, "UdpReceiver multicast interface");
  }

  fd_ = util::SocketFd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd_.valid()) throw SystemError("UdpReceiver: socket");
  if (multicast) {
    const int one = 1;
    if (::setsockopt(fd_.get(), SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one)) != 0) {
      throw SystemError("UdpReceiver: SO_REUSEADDR");
    }
  }
  if (options.receive_buffer_bytes > 0 &&
      ::setsockopt(fd_.get(), SOL_SOCKET, SO_RCVBUF, &options.receive_buffer_bytes,
                   sizeof(options.receive_buffer_bytes)) != 0) {
    throw SystemError("UdpReceiver: SO_RCVBUF");
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(options.port);
  addr.sin_addr.s_addr = bind_ip;
  if (::bind(fd_.get(), reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    throw SystemError("UdpReceiver: bind");
  }
  socklen_t len = sizeof(addr);
  if (::getsockname(fd_.get(), reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    throw SystemError("UdpReceiver: getsockname");
  }
  local_port_ = ntohs(addr.sin_port);
  if (multicast) {
    ip_mreq request{};
    request.imr_multiaddr.s_addr = group_ip;
    request.imr_interface.s_addr = iface_ip;
    if (::setsockopt(fd_.get(), IPPROTO_IP, IP_ADD_MEMBERSHIP, &request, sizeof(request)) != 0) {
      throw SystemError("UdpReceiver: IP_ADD_MEMBERSHIP");
    }
  }
  buffer_.resize(options.max_datagram_bytes);
}

std::optional<ReceivedDatagram> UdpReceiver::Receive(std::chrono::milliseconds timeout) {
  pollfd pfd{fd_.get(), POLLIN, 0};
  const int timeout_ms = timeout.count() < 0 ? 0 : static_cast<int>(std::min<int64_t>(timeout.count(), 1 << 30));
  const int ready = ::poll(&pfd, 1, timeout_ms);
  if (ready < 0) {
    if (errno == EINTR) return std::nullopt;
    throw SystemError("UdpReceiver: poll");
  }
  if (ready == 0) return std::nullopt;

  sockaddr_in from{};
  iovec iov{buffer_.data(), buffer_.size()};
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof(from);
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  // MSG_TRUNC: Linux returns the datagram's real length even when it did not fit.
  const ssize_t n = ::recvmsg(fd_.get(), &msg, MSG_TRUNC | MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) return std::nullopt;
    throw SystemError("UdpReceiver: recvmsg");
  }
  ReceivedDatagram out;
  out.wire_bytes = static_cast<std::size_t>(n);
  out.truncated = (msg.msg_flags & MSG_TRUNC) != 0 || out.wire_bytes > buffer_.size();
  out.bytes = std::span<const uint8_t>(buffer_.data(), std::min(out.wire_bytes, buffer_.size()));
  out.source_ip_be = from.sin_addr.s_addr;
  out.source_port = ntohs(from.sin_port);
  return out;
}

}  // namespace rockex::natnet
