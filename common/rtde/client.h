// A blocking RTDE client over TCP (protocol in rtde/protocol.h): connects,
// negotiates protocol version 2, reads the controller version, sets up one
// output and one input recipe, starts the synchronisation, then sends input
// data packages and receives output data packages.
//
// Every failure is an RtdeError with a one-line reason: the connection
// cannot be made, a reply does not come within `timeout`, the server refuses
// the version, a recipe or the start, the peer closes, or the byte stream's
// framing is lost. The client is then unusable; the caller makes a new one
// (reconnect). A data package of the wrong size or recipe is not fatal: it
// is skipped and counted (malformed_packages(), last_malformed()).
#pragma once

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "rtde/protocol.h"
#include "util/socket_fd.h"

namespace rockex::rtde {

struct RtdeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct ClientOptions {
  std::string host = "127.0.0.1";
  uint16_t port = kDefaultPort;
  double output_frequency_hz = 125.0;  // e-Series: up to 500, CB3: 125
  std::vector<std::string> outputs;    // output recipe (controller -> us)
  std::vector<std::string> inputs;     // input recipe (us -> controller); may be empty
  std::chrono::milliseconds timeout{1000};  // connect and each handshake reply
};

class Client {
 public:
  // Connects and runs the handshake up to START. Throws RtdeError.
  explicit Client(const ClientOptions& options);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  const ControllerVersion& controller_version() const { return version_; }
  const Recipe& output_recipe() const { return outputs_; }
  const Recipe& input_recipe() const { return inputs_; }

  // One input data package (values in the input recipe's order). Throws
  // RtdeError when the connection is gone, std::invalid_argument when the
  // values do not fit the recipe.
  void Send(std::span<const Value> inputs);
  // The output data packages received so far, oldest first, waiting up to
  // `timeout` for the first. Text messages are kept (TakeMessages). Throws
  // RtdeError on a closed connection or lost framing.
  std::vector<std::vector<Value>> Receive(std::chrono::nanoseconds timeout);
  std::vector<TextMessage> TakeMessages();
  // Sends PAUSE and waits for its answer (best effort at shutdown).
  void Pause();

  uint64_t malformed_packages() const { return malformed_; }
  const std::string& last_malformed() const { return last_malformed_; }

 private:
  void SendPackage(PackageType type, std::span<const uint8_t> payload = {});
  // Reads until a package of `type` arrives (data packages and messages in
  // between are kept), within options_.timeout.
  Package Await(PackageType type, const char* what);
  // Reads what the socket has, waiting up to `timeout`; false on timeout.
  bool ReadSome(std::chrono::nanoseconds timeout);
  void Dispatch(Package&& p);

  ClientOptions options_;
  util::SocketFd fd_;
  PackageReader reader_;
  ControllerVersion version_;
  Recipe outputs_, inputs_;
  bool started_ = false;
  std::vector<std::vector<Value>> data_;
  std::vector<Package> replies_;
  std::vector<TextMessage> messages_;
  uint64_t malformed_ = 0;
  std::string last_malformed_;
};

}  // namespace rockex::rtde
