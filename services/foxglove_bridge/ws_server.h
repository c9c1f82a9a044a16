// The bridge's network side: a Boost.Beast WebSocket server that speaks
// subprotocol foxglove.websocket.v1 and hands everything else to BridgeCore.
// One I/O thread (Run) serves every client; each connection reads client
// frames into the core and writes the frames the core queues for it, one
// write at a time, so a client that does not read only fills its own
// bounded queue in the core (where the oldest messages are dropped).
//
// A handshake that does not offer foxglove.websocket.v1, or beyond
// max_clients, gets an HTTP error response and is closed; a client frame
// larger than max_message_bytes closes that connection. No network input
// throws out of Run.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "services/foxglove_bridge/bridge_core.h"

namespace rockex::foxglove {

struct WsServerOptions {
  std::string address = "127.0.0.1";
  uint16_t port = 8765;           // 0: an ephemeral port (see port())
  std::size_t max_clients = 100;
  std::size_t max_message_bytes = 1 << 20;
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
