// The NatNet command channel (Motive's UDP port 1510): the messages a client
// sends and the replies it decodes, and the server side's encoders (the test
// servers and the simulator stand in for Motive). Layout from the NatNet
// SDK's PacketClient / NatNetClient.py; little endian; every message is
// uint16 message id, uint16 payload bytes, payload.
//
//   NAT_CONNECT (0)          client: 270 bytes: "Ping", NUL padding, [265..268] = the
//                            client's NatNet version (major, minor, build, revision)
//   NAT_SERVERINFO (1)       server: char[256] application name (NUL-terminated),
//                            uint8[4] application version, uint8[4] NatNet version,
//                            then (NatNet >= 3.0) uint64 high-resolution clock frequency (ticks/s),
//                            uint16 data port, uint8 multicast (bool), uint8[4] multicast group
//   NAT_REQUEST_MODELDEF (4) client: empty
//   NAT_MODELDEF (5)         server: int32 n, n x { int32 type, [>= 4.1: int32 bytes], description }
//        type 0 marker set:  name, int32 m, m x name
//        type 1 rigid body:  name, int32 id, int32 parent id, float[3] offset,
//                            int32 m, m x float[3] marker offset, m x int32 active label,
//                            [>= 4.0: m x marker name]
//        type 2 skeleton:    name, int32 id, int32 r, r x rigid body description
//        type 5 camera:      name, float[3] position, float[4] orientation
//        other types (force plate, device, asset): skipped by their byte size in
//        >= 4.1; before 4.1 they cannot be skipped, so decoding stops there and
//        what came before is kept (ModelDefinitions::complete = false).
//   NAT_KEEPALIVE (10)       client: empty (unicast: keeps the stream coming)
//   NAT_UNRECOGNIZED_REQUEST (100) server: the request was not understood
// Names are NUL-terminated, at most ParseLimits::kMaxNameBytes with the NUL.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "natnet/frame_parser.h"
#include "natnet/udp_sender.h"
#include "natnet/version.h"

namespace rockex::natnet {

inline constexpr uint16_t kMessageConnect = 0;
inline constexpr uint16_t kMessageServerInfo = 1;
inline constexpr uint16_t kMessageRequestModelDef = 4;
inline constexpr uint16_t kMessageModelDef = 5;
inline constexpr uint16_t kMessageKeepAlive = 10;
inline constexpr uint16_t kMessageUnrecognizedRequest = 100;

// The message id of a datagram (its first two bytes); nullopt below 4 bytes.
std::optional<uint16_t> MessageId(std::span<const uint8_t> datagram);

struct ServerInfo {
  std::string application;                 // "Motive"
  std::array<uint8_t, 4> application_version{};
  NatNetVersion natnet;                    // what the server streams
  uint64_t clock_frequency_hz = 0;         // of the camera timestamps (ticks/s); 0 if not sent
  uint16_t data_port = 0;
  bool multicast = false;
  std::array<uint8_t, 4> multicast_group{};
  friend bool operator==(const ServerInfo&, const ServerInfo&) = default;
};

struct RigidBodyDefinition {
  std::string name;
  int32_t id = 0;
  int32_t parent_id = -1;
  std::array<float, 3> offset{};
  int32_t markers = 0;
  friend bool operator==(const RigidBodyDefinition&, const RigidBodyDefinition&) = default;
};

struct ModelDefinitions {
  std::vector<RigidBodyDefinition> rigid_bodies;  // stand-alone ones (not skeleton bones)
  std::vector<std::string> marker_sets;
  int32_t skeletons = 0, cameras = 0, skipped = 0;  // skipped: other types (>= 4.1)
  bool complete = true;  // false: an unskippable type (< 4.1) stopped the decoding
  // The rigid body named `name` (exact, as in Motive), or nullptr.
  const RigidBodyDefinition* Find(const std::string& name) const;
};

// Client requests.
std::vector<uint8_t> EncodeConnect(NatNetVersion client_version);
std::vector<uint8_t> EncodeRequestModelDef();
std::vector<uint8_t> EncodeKeepAlive();

// Replies. The datagram includes the header. Never throw; the status says why
// a datagram was refused (the ParseError codes of frame_parser.h).
ParseStatus ParseServerInfo(std::span<const uint8_t> datagram, ServerInfo& out);
ParseStatus ParseModelDefinitions(std::span<const uint8_t> datagram, NatNetVersion version, ModelDefinitions& out);

// Server side (tests, simulator). Throws std::invalid_argument for names
// longer than the limit.
std::vector<uint8_t> EncodeServerInfo(const ServerInfo& info);
// Rigid bodies (with `markers` markers at the origin, named "Marker<k>"),
// then the marker sets' names as empty marker sets, then `cameras` cameras.
std::vector<uint8_t> EncodeModelDefinitions(const ModelDefinitions& defs, NatNetVersion version);

}  // namespace rockex::natnet
