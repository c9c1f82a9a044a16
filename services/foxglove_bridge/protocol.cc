#include "services/foxglove_bridge/protocol.h"

#include <nlohmann/json.hpp>

namespace rockex::foxglove {
namespace {

using nlohmann::json;

std::string Dump(const json& j) {
  // Replace invalid UTF-8 (an IDL comment, a rig id) instead of throwing.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

void PutLe(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

// A uint32 id field of a client message, or nullopt.
std::optional<uint32_t> Uint32Field(const json& obj, const char* key) {
  const auto it = obj.find(key);
  if (it == obj.end()) return std::nullopt;
  if (it->is_number_unsigned()) {
    const auto v = it->get<uint64_t>();
    if (v <= 0xffffffffULL) return static_cast<uint32_t>(v);
    return std::nullopt;
  }
  if (it->is_number_integer()) {
    const auto v = it->get<int64_t>();
    if (v >= 0 && v <= 0xffffffffLL) return static_cast<uint32_t>(v);
  }
  return std::nullopt;
}

ParsedClientMessage Error(std::string why) { return ParsedClientMessage{std::nullopt, std::move(why)}; }

}  // namespace

std::string ServerInfoJson(const ServerInfo& info) {
  json caps = json::array();
  if (info.time) caps.push_back("time");
  json j{{"op", "serverInfo"}, {"name", info.name}, {"capabilities", caps}, {"supportedEncodings", json::array()},
         {"metadata", info.metadata}, {"sessionId", info.session_id}};
  return Dump(j);
}

std::string AdvertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const Channel& c : channels) {
    list.push_back({{"id", c.id},
                    {"topic", c.topic},
                    {"encoding", c.encoding},
                    {"schemaName", c.schema_name},
                    {"schema", c.schema},
                    {"schemaEncoding", c.schema_encoding}});
  }
  return Dump(json{{"op", "advertise"}, {"channels", list}});
}

std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids) {
  return Dump(json{{"op", "unadvertise"}, {"channelIds", channel_ids}});
}

std::string StatusJson(StatusLevel level, std::string_view message, std::string_view id) {
  json j{{"op", "status"}, {"level", static_cast<int>(level)}, {"message", std::string(message)}};
  if (!id.empty()) j["id"] = std::string(id);
  return Dump(j);
}

std::string MessageDataFrame(uint32_t subscription_id, uint64_t log_time_ns, std::span<const uint8_t> payload) {
  std::string out;
  out.reserve(13 + payload.size());
  out.push_back(static_cast<char>(0x01));
  PutLe(out, subscription_id, 4);
  PutLe(out, log_time_ns, 8);
  out.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  return out;
}

std::string TimeFrame(uint64_t time_ns) {
  std::string out;
  out.push_back(static_cast<char>(0x02));
  PutLe(out, time_ns, 8);
  return out;
}

ParsedClientMessage ParseClientText(std::string_view text) {
  // No exceptions: a parse error is a discarded value. nlohmann's parser is
  // recursive; cap the depth by refusing deep input before parsing.
  int depth = 0, max_depth = 0;
  for (char ch : text) {
    if (ch == '[' || ch == '{') max_depth = std::max(max_depth, ++depth);
    if (ch == ']' || ch == '}') --depth;
  }
  if (max_depth > 16) return Error("message nested deeper than 16 levels");
  const json j = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Error("not JSON");
  if (!j.is_object()) return Error("not a JSON object");
  const auto op_it = j.find("op");
  if (op_it == j.end() || !op_it->is_string()) return Error("no string field 'op'");
  const std::string op = op_it->get<std::string>();
  if (op == "subscribe") {
    const auto subs = j.find("subscriptions");
    if (subs == j.end() || !subs->is_array()) return Error("subscribe: 'subscriptions' must be an array");
    Subscribe s;
    for (const json& e : *subs) {
      if (!e.is_object()) return Error("subscribe: each subscription must be an object");
      const auto id = Uint32Field(e, "id");
      const auto channel = Uint32Field(e, "channelId");
      if (!id || !channel) return Error("subscribe: 'id' and 'channelId' must be integers in [0, 2^32)");
      s.subscriptions.push_back({*id, *channel});
    }
    return {ClientMessage{std::move(s)}, {}};
  }
  if (op == "unsubscribe") {
    const auto ids = j.find("subscriptionIds");
    if (ids == j.end() || !ids->is_array()) return Error("unsubscribe: 'subscriptionIds' must be an array");
    Unsubscribe u;
    for (const json& e : *ids) {
      const json wrapper{{"id", e}};
      const auto id = Uint32Field(wrapper, "id");
      if (!id) return Error("unsubscribe: ids must be integers in [0, 2^32)");
      u.subscription_ids.push_back(*id);
    }
    return {ClientMessage{std::move(u)}, {}};
  }
  return {ClientMessage{UnsupportedOp{op}}, {}};
}

}  // namespace rockex::foxglove
