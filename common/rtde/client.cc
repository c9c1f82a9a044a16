// The blocking RTDE client (client.h).
#include "rtde/client.h"

#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>

namespace rockex::rtde {
namespace {

using Clock = std::chrono::steady_clock;

int PollMs(std::chrono::nanoseconds t) {
  if (t <= std::chrono::nanoseconds(0)) return 0;
  return static_cast<int>(std::max<int64_t>(1, std::chrono::ceil<std::chrono::milliseconds>(t).count()));
}

std::string Where(const ClientOptions& o) { return o.host + ":" + std::to_string(o.port); }

}  // namespace

Client::Client(const ClientOptions& options) : options_(options) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (const int rc = ::getaddrinfo(options_.host.c_str(), std::to_string(options_.port).c_str(), &hints, &res);
      rc != 0 || res == nullptr) {
    throw RtdeError("RTDE " + Where(options_) + ": cannot resolve host: " + ::gai_strerror(rc));
  }
  fd_ = util::SocketFd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0));
  if (!fd_.valid()) {
    ::freeaddrinfo(res);
    throw RtdeError(std::string("RTDE socket: ") + std::strerror(errno));
  }
  int rc = ::connect(fd_.get(), res->ai_addr, res->ai_addrlen);
  ::freeaddrinfo(res);
  if (rc != 0 && errno != EINPROGRESS) {
    throw RtdeError("RTDE " + Where(options_) + ": connect: " + std::strerror(errno));
  }
  if (rc != 0) {
    pollfd p{fd_.get(), POLLOUT, 0};
    if (::poll(&p, 1, PollMs(options_.timeout)) != 1) throw RtdeError("RTDE " + Where(options_) + ": connect timed out");
    int err = 0;
    socklen_t len = sizeof err;
    ::getsockopt(fd_.get(), SOL_SOCKET, SO_ERROR, &err, &len);
    if (err != 0) throw RtdeError("RTDE " + Where(options_) + ": connect: " + std::strerror(err));
  }
  const int one = 1;
  ::setsockopt(fd_.get(), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);

  bool accepted = false;
  SendPackage(PackageType::kRequestProtocolVersion, EncodeU16(kProtocolVersion));
  Package p = Await(PackageType::kRequestProtocolVersion, "protocol version");
  if (auto e = DecodeAccepted(p.payload, accepted)) throw RtdeError("RTDE protocol version reply: " + *e);
  if (!accepted) throw RtdeError("RTDE " + Where(options_) + ": the controller refused protocol version 2");

  SendPackage(PackageType::kGetUrcontrolVersion);
  p = Await(PackageType::kGetUrcontrolVersion, "controller version");
  if (auto e = DecodeControllerVersion(p.payload, version_)) throw RtdeError("RTDE " + *e);

  SendPackage(PackageType::kSetupOutputs, EncodeSetupOutputs(options_.output_frequency_hz, options_.outputs));
  p = Await(PackageType::kSetupOutputs, "output setup");
  if (auto e = DecodeSetupReply(p.payload, options_.outputs, outputs_)) throw RtdeError("RTDE outputs: " + *e);

  if (!options_.inputs.empty()) {
    const std::string joined = JoinNames(options_.inputs);
    SendPackage(PackageType::kSetupInputs, std::span(reinterpret_cast<const uint8_t*>(joined.data()), joined.size()));
    p = Await(PackageType::kSetupInputs, "input setup");
    if (auto e = DecodeSetupReply(p.payload, options_.inputs, inputs_)) throw RtdeError("RTDE inputs: " + *e);
  }

  SendPackage(PackageType::kStart);
  p = Await(PackageType::kStart, "start");
  if (auto e = DecodeAccepted(p.payload, accepted)) throw RtdeError("RTDE start reply: " + *e);
  if (!accepted) throw RtdeError("RTDE " + Where(options_) + ": the controller refused to start the synchronisation");
  started_ = true;
}

Client::~Client() = default;

void Client::SendPackage(PackageType type, std::span<const uint8_t> payload) {
  const std::vector<uint8_t> bytes = EncodePackage(type, payload);
  std::size_t sent = 0;
  const auto deadline = Clock::now() + options_.timeout;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd_.get(), bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) {
      pollfd p{fd_.get(), POLLOUT, 0};
      if (Clock::now() > deadline || ::poll(&p, 1, PollMs(deadline - Clock::now())) < 0) {
        throw RtdeError("RTDE " + Where(options_) + ": send timed out");
      }
      continue;
    }
    throw RtdeError("RTDE " + Where(options_) + ": send: " + std::strerror(errno));
  }
}

bool Client::ReadSome(std::chrono::nanoseconds timeout) {
  pollfd p{fd_.get(), POLLIN, 0};
  const int rc = ::poll(&p, 1, PollMs(timeout));
  if (rc == 0) return false;
  if (rc < 0) {
    if (errno == EINTR) return false;
    throw RtdeError(std::string("RTDE poll: ") + std::strerror(errno));
  }
  uint8_t buf[8192];
  bool any = false;
  while (true) {
    const ssize_t n = ::recv(fd_.get(), buf, sizeof buf, 0);
    if (n > 0) {
      reader_.Append(std::span(buf, static_cast<std::size_t>(n)));
      any = true;
      continue;
    }
    if (n == 0) throw RtdeError("RTDE " + Where(options_) + ": connection closed by the controller");
    if (errno == EAGAIN || errno == EWOULDBLOCK) break;
    if (errno == EINTR) continue;
    throw RtdeError("RTDE " + Where(options_) + ": recv: " + std::strerror(errno));
  }
  while (auto pkg = reader_.Next()) Dispatch(std::move(*pkg));
  if (reader_.failed()) throw RtdeError("RTDE " + Where(options_) + ": " + reader_.error());
  return any;
}

void Client::Dispatch(Package&& p) {
  switch (static_cast<PackageType>(p.type)) {
    case PackageType::kDataPackage: {
      if (!started_) break;  // data before START's reply: the guide allows none; ignore
      std::vector<Value> values;
      if (auto e = DecodeData(outputs_, p.payload, values)) {
        ++malformed_;
        last_malformed_ = *e;
      } else {
        data_.push_back(std::move(values));
      }
      break;
    }
    case PackageType::kTextMessage: {
      TextMessage m;
      if (auto e = DecodeTextMessage(p.payload, m)) {
        ++malformed_;
        last_malformed_ = *e;
      } else {
        messages_.push_back(std::move(m));
      }
      break;
    }
    case PackageType::kRequestProtocolVersion:
    case PackageType::kGetUrcontrolVersion:
    case PackageType::kSetupOutputs:
    case PackageType::kSetupInputs:
    case PackageType::kStart:
    case PackageType::kPause: replies_.push_back(std::move(p)); break;
    default:
      ++malformed_;
      last_malformed_ = "unknown package type " + std::to_string(p.type);
  }
}

Package Client::Await(PackageType type, const char* what) {
  const auto deadline = Clock::now() + options_.timeout;
  while (true) {
    for (auto it = replies_.begin(); it != replies_.end(); ++it) {
      if (it->type == static_cast<uint8_t>(type)) {
        Package p = std::move(*it);
        replies_.erase(it);
        return p;
      }
    }
    const auto left = deadline - Clock::now();
    if (left <= std::chrono::nanoseconds(0)) {
      throw RtdeError("RTDE " + Where(options_) + ": no " + what + " reply within " +
                      std::to_string(options_.timeout.count()) + " ms");
    }
    ReadSome(left);
  }
}

void Client::Send(std::span<const Value> inputs) {
  const std::vector<uint8_t> payload = EncodeData(inputs_, inputs);
  SendPackage(PackageType::kDataPackage, payload);
}

std::vector<std::vector<Value>> Client::Receive(std::chrono::nanoseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  if (data_.empty()) ReadSome(timeout);
  while (data_.empty() && Clock::now() < deadline) ReadSome(deadline - Clock::now());
  if (!data_.empty()) ReadSome(std::chrono::nanoseconds(0));  // drain what else arrived
  std::vector<std::vector<Value>> out;
  out.swap(data_);
  return out;
}

std::vector<TextMessage> Client::TakeMessages() {
  std::vector<TextMessage> out;
  out.swap(messages_);
  return out;
}

void Client::Pause() {
  SendPackage(PackageType::kPause);
  bool accepted = false;
  const Package p = Await(PackageType::kPause, "pause");
  if (auto e = DecodeAccepted(p.payload, accepted)) throw RtdeError("RTDE pause reply: " + *e);
  started_ = false;
}

}  // namespace rockex::rtde
