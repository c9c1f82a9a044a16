// The bridge's network side: a Boost.Beast WebSocket server that speaks
// subprotocol foxglove.websocket.v1 and hands everything else to BridgeCore.
// One I/O thread (Run) serves every client; each connection reads client
// frames into the core and writes the frames the core queues for it, one
// write at a time, so a client that does not read only fills its own
// bounded queue in the core (where the oldest messages are dropped).
//
// A handshake that does not offer foxglove.websocket.v1, or beyond
// max_clients, gets an HTTP error response and is closed. A client message
// larger than max_message_bytes is read on to its end and discarded (memory
// stays bounded by the limit), and the client gets an error status
// (BridgeCore::OnOversized); the connection stays up. A client whose writer
// is stuck (BridgeCore::CheckStalled, polled every stall_check_interval)
// is logged and its TCP connection closed at once: a peer that does not
// read would never read a close frame either. No network input throws out
// of Run.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "services/foxglove_bridge/bridge_core.h"

namespace rockex::foxglove {

struct WsServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8765;           // 0: an ephemeral port (see port())
  std::size_t max_clients = 100;
  std::size_t max_message_bytes = 1 << 20;  // >= 1
  std::chrono::milliseconds stall_check_interval{250};
};

class WsServer {
 public:
  // Binds and listens; throws std::runtime_error (bad address, port in use).
  WsServer(BridgeCore& core, WsServerOptions options);
  ~WsServer();
  WsServer(const WsServer&) = delete;
  WsServer& operator=(const WsServer&) = delete;

  uint16_t port() const;
  // Serves until Stop(); call from one thread.
  void Run();
  // From any thread.
  void Stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rockex::foxglove
