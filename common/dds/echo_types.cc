// JSON of the test-only Echo types (dds/echo_types.h).
#include "dds/echo_types.h"

#include <cstring>
#include <string>
#include <vector>

namespace rockex::dds {
namespace {
template <std::size_t N>
std::string Str(const char (&s)[N]) {
  return std::string(s, strnlen(s, N));
}
nlohmann::json Payload(const dds_sequence_octet& s) {
  if (s._buffer == nullptr) return nlohmann::json::array();
  return nlohmann::json(std::vector<uint8_t>(s._buffer, s._buffer + s._length));
}
}  // namespace

nlohmann::json ToJson(const rockex_EchoRequest& s) {
  return {{"client_id", s.client_id}, {"seq", s.seq}, {"target_server", Str(s.target_server)},
          {"value", s.value},         {"payload", Payload(s.payload)}};
}

nlohmann::json ToJson(const rockex_EchoReply& s) {
  return {{"client_id", s.client_id}, {"seq", s.seq},     {"server_id", Str(s.server_id)},
          {"status", s.status},       {"error", Str(s.error)}, {"value", s.value},
          {"payload", Payload(s.payload)}};
}

}  // namespace rockex::dds
