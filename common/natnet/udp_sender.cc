// UDP/IPv4 sender (POSIX).
#include "natnet/udp_sender.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cerrno>
#include <stdexcept>
#include <system_error>

#include "natnet/frame.h"

namespace rockex::natnet {
using util::socket_detail::ParseIpv4;
using util::socket_detail::SystemError;

UdpSender::UdpSender(const UdpSenderOptions& options) {
  destination_ip_be_ = ParseIpv4(options.destination_address, "UdpSender destination");
  if (options.destination_port == 0) throw std::invalid_argument("UdpSender: destination port must be 1..65535");
  if (options.multicast_ttl < 0 || options.multicast_ttl > 255) {
    throw std::invalid_argument("UdpSender: multicast_ttl must be 0..255");
  }
  destination_port_ = options.destination_port;
  multicast_ = IN_MULTICAST(ntohl(destination_ip_be_));

  fd_ = util::SocketFd(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  if (!fd_.valid()) throw SystemError("UdpSender: socket");
  if (multicast_) {
    const unsigned char ttl = static_cast<unsigned char>(options.multicast_ttl);
    const unsigned char loop = options.multicast_loopback ? 1 : 0;
    if (::setsockopt(fd_.get(), IPPROTO_IP, IP_MULTICAST_TTL, &ttl, sizeof(ttl)) != 0) {
      throw SystemError("UdpSender: IP_MULTICAST_TTL");
    }
    if (::setsockopt(fd_.get(), IPPROTO_IP, IP_MULTICAST_LOOP, &loop, sizeof(loop)) != 0) {
      throw SystemError("UdpSender: IP_MULTICAST_LOOP");
    }
    if (!options.multicast_interface_address.empty()) {
      in_addr iface{};
      iface.s_addr = ParseIpv4(options.multicast_interface_address, "UdpSender multicast interface");
      if (::setsockopt(fd_.get(), IPPROTO_IP, IP_MULTICAST_IF, &iface, sizeof(iface)) != 0) {
        throw SystemError("UdpSender: IP_MULTICAST_IF");
      }
    }
  }
}

void UdpSender::Send(std::span<const uint8_t> datagram) {
  if (datagram.size() > kMaxDatagramBytes) {
    throw std::invalid_argument("UdpSender: datagram of " + std::to_string(datagram.size()) +
                                " bytes exceeds the UDP maximum");
  }
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(destination_port_);
  to.sin_addr.s_addr = destination_ip_be_;
  ssize_t sent = -1;
  do {
    sent = ::sendto(fd_.get(), datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&to),
                    sizeof(to));
  } while (sent < 0 && errno == EINTR);
  if (sent < 0) throw SystemError("UdpSender: sendto");
}

}  // namespace rockex::natnet
