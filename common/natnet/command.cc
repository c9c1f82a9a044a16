// The NatNet command channel codec (command.h).
#include "natnet/command.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "natnet/byte_io.h"

namespace rockex::natnet {
namespace {

using detail::ByteReader;
using detail::ByteWriter;

constexpr std::size_t kConnectPayloadBytes = 270;
constexpr std::size_t kServerNameBytes = 256;

ParseStatus Fail(ParseError code, const char* field, std::size_t offset, int64_t value = 0) {
  return ParseStatus{code, field, offset, value};
}

// Checks the header (id and payload size); the reader is left after it.
ParseStatus Header(std::span<const uint8_t> datagram, uint16_t expected_id, ByteReader& r) {
  if (datagram.size() < kHeaderBytes) return Fail(ParseError::kTooShort, "header", 0, static_cast<int64_t>(datagram.size()));
  if (datagram.size() > kMaxDatagramBytes) return Fail(ParseError::kOversized, "header", 0, static_cast<int64_t>(datagram.size()));
  uint16_t id = 0, size = 0;
  r.ReadU16(id);
  r.ReadU16(size);
  if (id != expected_id) return Fail(ParseError::kNotFrameOfData, "message id", 0, id);
  if (size > datagram.size() - kHeaderBytes) return Fail(ParseError::kTruncated, "header", 0, size);
  if (size < datagram.size() - kHeaderBytes) return Fail(ParseError::kTrailingBytes, "header", 0, size);
  return {};
}

void Name(ByteWriter& w, std::vector<uint8_t>& out, const std::string& name) {
  if (name.size() + 1 > ParseLimits::kMaxNameBytes) throw std::invalid_argument("NatNet name longer than 255 bytes: " + name);
  (void)w;
  out.insert(out.end(), name.begin(), name.end());
  out.push_back(0);
}

std::vector<uint8_t> Message(uint16_t id, const std::vector<uint8_t>& payload) {
  std::vector<uint8_t> out(kHeaderBytes + payload.size());
  out[0] = static_cast<uint8_t>(id);
  out[1] = static_cast<uint8_t>(id >> 8);
  out[2] = static_cast<uint8_t>(payload.size());
  out[3] = static_cast<uint8_t>(payload.size() >> 8);
  std::copy(payload.begin(), payload.end(), out.begin() + kHeaderBytes);
  return out;
}

}  // namespace

std::optional<uint16_t> MessageId(std::span<const uint8_t> d) {
  if (d.size() < kHeaderBytes) return std::nullopt;
  return static_cast<uint16_t>(d[0] | (d[1] << 8));
}

const RigidBodyDefinition* ModelDefinitions::Find(const std::string& name) const {
  for (const auto& b : rigid_bodies) {
    if (b.name == name) return &b;
  }
  return nullptr;
}

std::vector<uint8_t> EncodeConnect(NatNetVersion v) {
  std::vector<uint8_t> p(kConnectPayloadBytes, 0);
  std::memcpy(p.data(), "Ping", 4);
  p[265] = v.major;
  p[266] = v.minor;
  p[267] = v.build;
  p[268] = v.revision;
  return Message(kMessageConnect, p);
}
std::vector<uint8_t> EncodeRequestModelDef() { return Message(kMessageRequestModelDef, {}); }
std::vector<uint8_t> EncodeKeepAlive() { return Message(kMessageKeepAlive, {}); }

ParseStatus ParseServerInfo(std::span<const uint8_t> datagram, ServerInfo& out) {
  ByteReader r(datagram);
  if (auto s = Header(datagram, kMessageServerInfo, r); !s.ok()) return s;
  if (r.remaining() < kServerNameBytes + 8) return Fail(ParseError::kOutOfData, "server info", r.offset());
  ServerInfo info;
  const auto name = datagram.subspan(r.offset(), kServerNameBytes);
  const auto nul = std::find(name.begin(), name.end(), uint8_t{0});
  if (nul == name.end()) return Fail(ParseError::kBadString, "application name", r.offset());
  info.application.assign(name.begin(), nul);
  r.Skip(kServerNameBytes);
  for (auto& b : info.application_version) {
    uint8_t x = datagram[r.offset()];
    r.Skip(1);
    b = x;
  }
  std::array<uint8_t, 4> nn{};
  for (auto& b : nn) {
    b = datagram[r.offset()];
    r.Skip(1);
  }
  info.natnet = NatNetVersion{nn[0], nn[1], nn[2], nn[3]};
  if (r.remaining() > 0) {  // NatNet >= 3.0: the connection details
    if (r.remaining() != 8 + 2 + 1 + 4) return Fail(ParseError::kOutOfData, "server connection info", r.offset(), static_cast<int64_t>(r.remaining()));
    r.ReadU64(info.clock_frequency_hz);
    r.ReadU16(info.data_port);
    info.multicast = datagram[r.offset()] != 0;
    r.Skip(1);
    for (auto& b : info.multicast_group) {
      b = datagram[r.offset()];
      r.Skip(1);
    }
  }
  out = std::move(info);
  return {};
}

namespace {

// One rigid body description (also a skeleton bone).
ParseStatus RigidBodyDescription(ByteReader& r, NatNetVersion v, RigidBodyDefinition& b) {
  std::string_view name;
  if (!r.ReadCString(ParseLimits::kMaxNameBytes, name)) return Fail(ParseError::kBadString, "rigid body name", r.offset());
  b.name = std::string(name);
  if (!r.ReadI32(b.id) || !r.ReadI32(b.parent_id)) return Fail(ParseError::kOutOfData, "rigid body id", r.offset());
  for (float& f : b.offset) {
    if (!r.ReadF32(f)) return Fail(ParseError::kOutOfData, "rigid body offset", r.offset());
  }
  if (!r.ReadI32(b.markers)) return Fail(ParseError::kOutOfData, "rigid body marker count", r.offset());
  if (b.markers < 0 || b.markers > ParseLimits::kMaxMarkersPerSet) {
    return Fail(ParseError::kCountOutOfRange, "rigid body marker count", r.offset() - 4, b.markers);
  }
  if (!r.Skip(static_cast<std::size_t>(b.markers) * 16)) return Fail(ParseError::kOutOfData, "rigid body markers", r.offset());
  if (v.AtLeast(4, 0)) {
    for (int32_t k = 0; k < b.markers; ++k) {
      std::string_view m;
      if (!r.ReadCString(ParseLimits::kMaxNameBytes, m)) return Fail(ParseError::kBadString, "rigid body marker name", r.offset());
    }
  }
  return {};
}

}  // namespace

ParseStatus ParseModelDefinitions(std::span<const uint8_t> datagram, NatNetVersion v, ModelDefinitions& out) {
  if (!v.IsSupported()) return Fail(ParseError::kUnsupportedVersion, "version", 0, v.major * 100 + v.minor);
  ByteReader r(datagram);
  if (auto s = Header(datagram, kMessageModelDef, r); !s.ok()) return s;
  int32_t n = 0;
  if (!r.ReadI32(n)) return Fail(ParseError::kOutOfData, "dataset count", r.offset());
  constexpr int32_t kMaxDatasets = 10000;
  if (n < 0 || n > kMaxDatasets) return Fail(ParseError::kCountOutOfRange, "dataset count", r.offset() - 4, n);
  ModelDefinitions d;
  const bool sized = v.HasSectionSizes();
  for (int32_t i = 0; i < n; ++i) {
    int32_t type = 0, bytes = -1;
    if (!r.ReadI32(type)) return Fail(ParseError::kOutOfData, "dataset type", r.offset());
    if (sized && !r.ReadI32(bytes)) return Fail(ParseError::kOutOfData, "dataset size", r.offset());
    if (sized && (bytes < 0 || static_cast<std::size_t>(bytes) > r.remaining())) {
      return Fail(ParseError::kSectionSizeMismatch, "dataset size", r.offset() - 4, bytes);
    }
    const std::size_t start = r.offset();
    if (type == 0) {
      std::string_view name;
      int32_t m = 0;
      if (!r.ReadCString(ParseLimits::kMaxNameBytes, name)) return Fail(ParseError::kBadString, "marker set name", r.offset());
      if (!r.ReadI32(m)) return Fail(ParseError::kOutOfData, "marker set count", r.offset());
      if (m < 0 || m > ParseLimits::kMaxMarkersPerSet) return Fail(ParseError::kCountOutOfRange, "marker set count", r.offset() - 4, m);
      for (int32_t k = 0; k < m; ++k) {
        std::string_view mn;
        if (!r.ReadCString(ParseLimits::kMaxNameBytes, mn)) return Fail(ParseError::kBadString, "marker name", r.offset());
      }
      d.marker_sets.emplace_back(name);
    } else if (type == 1) {
      RigidBodyDefinition b;
      if (auto s = RigidBodyDescription(r, v, b); !s.ok()) return s;
      d.rigid_bodies.push_back(std::move(b));
    } else if (type == 2) {
      std::string_view name;
      int32_t id = 0, bones = 0;
      if (!r.ReadCString(ParseLimits::kMaxNameBytes, name)) return Fail(ParseError::kBadString, "skeleton name", r.offset());
      if (!r.ReadI32(id) || !r.ReadI32(bones)) return Fail(ParseError::kOutOfData, "skeleton", r.offset());
      if (bones < 0 || bones > ParseLimits::kMaxBonesPerSkeleton) return Fail(ParseError::kCountOutOfRange, "skeleton bones", r.offset() - 4, bones);
      for (int32_t k = 0; k < bones; ++k) {
        RigidBodyDefinition bone;
        if (auto s = RigidBodyDescription(r, v, bone); !s.ok()) return s;
      }
      ++d.skeletons;
    } else if (type == 5) {
      std::string_view name;
      if (!r.ReadCString(ParseLimits::kMaxNameBytes, name)) return Fail(ParseError::kBadString, "camera name", r.offset());
      if (!r.Skip(28)) return Fail(ParseError::kOutOfData, "camera pose", r.offset());
      ++d.cameras;
    } else if (sized) {
      r.Skip(static_cast<std::size_t>(bytes));
      ++d.skipped;
    } else {
      d.complete = false;  // force plate, device, asset ... before 4.1: no size to skip by
      out = std::move(d);
      return {};
    }
    if (sized && r.offset() - start != static_cast<std::size_t>(bytes)) {
      return Fail(ParseError::kSectionSizeMismatch, "dataset size", start - 4, bytes);
    }
  }
  if (r.remaining() != 0) return Fail(ParseError::kUnusedPayload, "model definitions", r.offset(), static_cast<int64_t>(r.remaining()));
  out = std::move(d);
  return {};
}

std::vector<uint8_t> EncodeServerInfo(const ServerInfo& info) {
  if (info.application.size() + 1 > kServerNameBytes) throw std::invalid_argument("application name too long");
  std::vector<uint8_t> p(kServerNameBytes, 0);
  std::memcpy(p.data(), info.application.data(), info.application.size());
  p.insert(p.end(), info.application_version.begin(), info.application_version.end());
  p.insert(p.end(), {info.natnet.major, info.natnet.minor, info.natnet.build, info.natnet.revision});
  ByteWriter w(p);
  w.U64(info.clock_frequency_hz);
  w.U16(info.data_port);
  p.push_back(info.multicast ? 1 : 0);
  p.insert(p.end(), info.multicast_group.begin(), info.multicast_group.end());
  return Message(kMessageServerInfo, p);
}

std::vector<uint8_t> EncodeModelDefinitions(const ModelDefinitions& defs, NatNetVersion v) {
  if (!v.IsSupported()) throw std::invalid_argument("unsupported NatNet version " + ToString(v));
  std::vector<uint8_t> p;
  ByteWriter w(p);
  w.I32(static_cast<int32_t>(defs.rigid_bodies.size() + defs.marker_sets.size()) + defs.cameras);
  const bool sized = v.HasSectionSizes();
  auto begin = [&](int32_t type) {
    w.I32(type);
    const std::size_t at = p.size();
    if (sized) w.I32(0);
    return at;
  };
  auto end = [&](std::size_t at) {
    if (sized) w.PatchU32(at, static_cast<uint32_t>(p.size() - at - 4));
  };
  for (const auto& b : defs.rigid_bodies) {
    const std::size_t at = begin(1);
    Name(w, p, b.name);
    w.I32(b.id);
    w.I32(b.parent_id);
    for (float f : b.offset) w.F32(f);
    w.I32(b.markers);
    for (int32_t k = 0; k < b.markers; ++k) {
      for (int c = 0; c < 3; ++c) w.F32(0.0f);
    }
    for (int32_t k = 0; k < b.markers; ++k) w.I32(k + 1);
    if (v.AtLeast(4, 0)) {
      for (int32_t k = 0; k < b.markers; ++k) Name(w, p, "Marker" + std::to_string(k + 1));
    }
    end(at);
  }
  for (const auto& m : defs.marker_sets) {
    const std::size_t at = begin(0);
    Name(w, p, m);
    w.I32(0);
    end(at);
  }
  for (int32_t c = 0; c < defs.cameras; ++c) {
    const std::size_t at = begin(5);
    Name(w, p, "Camera" + std::to_string(c + 1));
    for (int k = 0; k < 6; ++k) w.F32(0.0f);
    w.F32(1.0f);
    end(at);
  }
  if (p.size() > kMaxDatagramBytes - kHeaderBytes) throw std::invalid_argument("model definitions too large for one datagram");
  return Message(kMessageModelDef, p);
}

}  // namespace rockex::natnet
