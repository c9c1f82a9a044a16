// The Foxglove WebSocket protocol v1 (subprotocol "foxglove.websocket.v1",
// github.com/foxglove/ws-protocol docs/spec.md) as far as this bridge
// speaks it: the server's serverInfo, status, advertise, unadvertise (JSON
// text frames) and message data, time (binary frames, little-endian), and
// the client's subscribe / unsubscribe. No I/O here: bytes in, bytes out.
//
// Server binary frames:
//   message data: 0x01 | uint32 subscription id | uint64 log time (ns) | payload
//   time:         0x02 | uint64 time (ns)
// A client text frame is a JSON object with a string "op"; anything else
// (not JSON, no op, wrong field types, ids outside uint32) parses to an
// error in words, never an exception.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace rockex::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

enum class StatusLevel : int { kInfo = 0, kWarning = 1, kError = 2 };

// One server channel as advertised.
struct Channel {
  uint32_t id = 0;
  std::string topic;            // "/rig1/BucketState"
  std::string encoding;         // message encoding: "cdr", "json"
  std::string schema_name;      // "rockex::BucketState", "foxglove.SceneUpdate"
  std::string schema;           // the schema text (IDL, JSON Schema)
  std::string schema_encoding;  // "omgidl", "jsonschema"
};

struct ServerInfo {
  std::string name;
  bool time = false;            // capability "time": the server sends time frames
  std::map<std::string, std::string> metadata;
  std::string session_id;
};

std::string ServerInfoJson(const ServerInfo& info);
std::string AdvertiseJson(const std::vector<Channel>& channels);
std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids);
std::string StatusJson(StatusLevel level, std::string_view message, std::string_view id = {});
std::string MessageDataFrame(uint32_t subscription_id, uint64_t log_time_ns, std::span<const uint8_t> payload);
std::string TimeFrame(uint64_t time_ns);

// Client messages.
struct Subscription {
  uint32_t id = 0;
  uint32_t channel_id = 0;
};
struct Subscribe {
  std::vector<Subscription> subscriptions;
};
struct Unsubscribe {
  std::vector<uint32_t> subscription_ids;
};
// Well-formed, with an op this server does not implement ("advertise",
// "getParameters", ...: capabilities it does not declare).
struct UnsupportedOp {
  std::string op;
};
using ClientMessage = std::variant<Subscribe, Unsubscribe, UnsupportedOp>;

struct ParsedClientMessage {
  std::optional<ClientMessage> message;  // nullopt: malformed, see error
  std::string error;
};

// Parses one client text frame (any bytes: invalid UTF-8, deep nesting and
// huge numbers included).
ParsedClientMessage ParseClientText(std::string_view text);

}  // namespace rockex::foxglove
