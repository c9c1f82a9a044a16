// Move-only owner of a POSIX file descriptor; closes it on destruction. And
// the small socket helpers the socket users share (NatNet UDP, RTDE TCP).
#pragma once

#include <arpa/inet.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

namespace rockex::util {

class SocketFd {
 public:
  SocketFd() = default;
  explicit SocketFd(int fd) : fd_(fd) {}
  SocketFd(const SocketFd&) = delete;
  SocketFd& operator=(const SocketFd&) = delete;
  SocketFd(SocketFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  SocketFd& operator=(SocketFd&& other) noexcept {
    if (this != &other) {
      Reset();
      fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
  }
  ~SocketFd() { Reset(); }

  int get() const { return fd_; }
  bool valid() const { return fd_ >= 0; }
  void Reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_ = -1;
};

namespace socket_detail {
// A dotted IPv4 address in network byte order; throws std::invalid_argument
// naming `what`.
inline uint32_t ParseIpv4(const std::string& text, const char* what) {
  in_addr addr{};
  if (::inet_pton(AF_INET, text.c_str(), &addr) != 1) {
    throw std::invalid_argument(std::string(what) + ": '" + text + "' is not a dotted IPv4 address");
  }
  return addr.s_addr;
}

// errno as an exception for `what`.
inline std::system_error SystemError(const char* what) {
  return std::system_error(errno, std::generic_category(), what);
}
}  // namespace socket_detail

}  // namespace rockex::util
