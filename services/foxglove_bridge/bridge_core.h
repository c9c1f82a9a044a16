// The bridge's protocol side without a network: channels, clients, their
// subscriptions and their outgoing queues. The WebSocket server feeds it
// what clients send and writes what it queues; the DDS side publishes into
// it. Thread-safe (one mutex): DDS thread and network thread call it.
//
// Event protocol, per client:
//   Connect       -> queues serverInfo, then one advertise of every channel
//   OnText        -> subscribe / unsubscribe; anything malformed or
//                    unsupported queues a status (level error or warning)
//                    back, the connection stays up
//   OnBinary      -> status error (no clientPublish, no services declared)
//   OnOversized   -> status error (a message over the server's size limit,
//                    read and discarded by the server); the client stays
//   Publish       -> one message-data frame per subscribed client
//   AddChannel / RemoveChannel -> advertise / unadvertise to every client
//                    (unadvertise ends the channel's subscriptions)
//   Pop           -> the next frame to write, in queue order; when there is
//                    none the client is marked idle and its `wake` is called
//                    (outside the lock) the next time a frame is queued
//   Disconnect    -> forgets the client
//
// A slow or stuck client never slows the publisher: its queue holds at most
// `max_queued_messages` droppable frames (message data, time); pushing one
// more drops the oldest droppable frame and counts it. Control frames
// (serverInfo, advertise, status) are never dropped, except statuses
// beyond `max_queued_control` pending control frames (a client that sends
// garbage without reading), which are counted as dropped statuses.
//
// A stuck client is found by its writer: from the moment a frame is queued
// for an idle client, the writer owes a Pop; each Pop (the previous frame
// written, or the queue found empty) settles that debt. A client whose
// writer has owed a Pop for stall_timeout or longer (one write that has not
// completed: the peer stopped reading and TCP is full) is reported once by
// CheckStalled, for the server to close; a slow client that still reads
// now and then only loses its oldest messages. Times come from `clock`.
#pragma once

#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "services/foxglove_bridge/protocol.h"

namespace rockex::foxglove {

struct Frame {
  bool binary = false;
  std::string data;
};

struct BridgeLimits {
  std::size_t max_queued_messages = 1024;  // per client, >= 1
  std::size_t max_queued_control = 256;    // per client, >= 1
  std::chrono::nanoseconds stall_timeout = std::chrono::seconds(5);  // > 0
  std::function<std::chrono::steady_clock::time_point()> clock = [] { return std::chrono::steady_clock::now(); };
};

struct ClientStats {
  uint64_t id = 0;
  std::string peer;
  uint64_t queued = 0;           // frames queued over the connection's life
  uint64_t popped = 0;           // frames handed to the writer
  uint64_t dropped = 0;          // droppable frames dropped (oldest first)
  uint64_t dropped_status = 0;   // statuses not queued (control queue full)
  uint64_t malformed = 0;        // client messages answered with an error status
  uint64_t oversized = 0;        // of those, messages over the size limit
  bool stalled = false;          // reported by CheckStalled (to be closed)
  std::chrono::nanoseconds writer_waiting{0};  // how long the writer has owed a Pop (0: idle)
  std::size_t queue_depth = 0;
  std::size_t queue_high_water = 0;
  std::size_t subscriptions = 0;
};

// Over the server's life, gone clients included.
struct BridgeTotals {
  uint64_t clients = 0;
  uint64_t dropped = 0;
  uint64_t dropped_status = 0;
  uint64_t malformed = 0;
  uint64_t stalled = 0;  // clients reported by CheckStalled
};

class BridgeCore {
 public:
  using ClientId = uint64_t;
  using Wake = std::function<void()>;

  // Throws std::invalid_argument for a zero limit or a missing clock.
  BridgeCore(ServerInfo info, BridgeLimits limits);

  // Returns the channel id (channel.id is ignored; ids count from 1).
  uint32_t AddChannel(Channel channel);
  void RemoveChannel(uint32_t channel_id);
  std::vector<Channel> channels() const;

  ClientId Connect(std::string peer, Wake wake);
  // Returns the client's final counters (nullopt: unknown client).
  std::optional<ClientStats> Disconnect(ClientId client);

  void OnText(ClientId client, std::string_view text);
  void OnBinary(ClientId client, std::span<const uint8_t> data);
  // A message of `size_bytes` the server would not keep (limit `max_bytes`).
  void OnOversized(ClientId client, uint64_t size_bytes, uint64_t max_bytes);

  void Publish(uint32_t channel_id, uint64_t log_time_ns, std::span<const uint8_t> payload);
  // A time frame to every client (only when the server info declares time).
  void PublishTime(uint64_t time_ns);
  // True when some client subscribes to the channel (callers may skip
  // building a payload nobody receives).
  bool HasSubscribers(uint32_t channel_id) const;

  std::optional<Frame> Pop(ClientId client);

  // The client's counters when its writer has owed a Pop for stall_timeout
  // or longer and it was not reported before (then stalled = true and the
  // totals count it); nullopt otherwise (unknown client included).
  std::optional<ClientStats> CheckStalled(ClientId client);

  std::vector<ClientStats> Stats() const;
  BridgeTotals Totals() const;
  std::size_t client_count() const;

 private:
  struct Queued {
    Frame frame;
    bool droppable = false;
  };
  struct Client {
    std::string peer;
    Wake wake;
    std::deque<Queued> queue;
    std::size_t droppable_count = 0;
    bool idle = true;  // the writer found the queue empty; wake on the next push
    std::chrono::steady_clock::time_point writer_since{};  // when not idle: since the writer owes a Pop
    std::map<uint32_t, uint32_t> subscription_to_channel;
    std::map<uint32_t, uint32_t> channel_to_subscription;
    ClientStats stats;
  };

  // Push under lock; returns the wake to call after unlocking (or empty).
  Wake PushLocked(Client& c, Frame frame, bool droppable, bool is_status = false);
  Wake StatusLocked(Client& c, StatusLevel level, const std::string& message);
  static void CallAll(std::vector<Wake>& wakes);
  ClientStats StatsLocked(const Client& c) const;

  mutable std::mutex mutex_;
  ServerInfo info_;
  BridgeLimits limits_;
  std::map<uint32_t, Channel> channels_;
  uint32_t next_channel_id_ = 1;
  std::map<ClientId, Client> clients_;
  ClientId next_client_id_ = 1;
  BridgeTotals gone_;  // counters of disconnected clients
};

}  // namespace rockex::foxglove
