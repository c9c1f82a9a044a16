// RTDE encoding and decoding (protocol.h).
#include "rtde/protocol.h"

#include <bit>
#include <cmath>
#include <stdexcept>

namespace rockex::rtde {
namespace {

struct TypeInfo {
  DataType type;
  const char* name;
  std::size_t count;
  std::size_t element_bytes;
};
constexpr TypeInfo kTypes[] = {
    {DataType::kBool, "BOOL", 1, 1},           {DataType::kUint8, "UINT8", 1, 1},
    {DataType::kUint32, "UINT32", 1, 4},       {DataType::kUint64, "UINT64", 1, 8},
    {DataType::kInt32, "INT32", 1, 4},         {DataType::kDouble, "DOUBLE", 1, 8},
    {DataType::kVector3d, "VECTOR3D", 3, 8},   {DataType::kVector6d, "VECTOR6D", 6, 8},
    {DataType::kVector6Int32, "VECTOR6INT32", 6, 4}, {DataType::kVector6Uint32, "VECTOR6UINT32", 6, 4},
};
const TypeInfo& Info(DataType t) { return kTypes[static_cast<int>(t)]; }

void PutBe(std::vector<uint8_t>& out, uint64_t x, std::size_t bytes) {
  for (std::size_t i = 0; i < bytes; ++i) out.push_back(static_cast<uint8_t>(x >> (8 * (bytes - 1 - i))));
}
uint64_t GetBe(std::span<const uint8_t> in, std::size_t at, std::size_t bytes) {
  uint64_t x = 0;
  for (std::size_t i = 0; i < bytes; ++i) x = (x << 8) | in[at + i];
  return x;
}

void PutElement(std::vector<uint8_t>& out, DataType t, double x) {
  switch (t) {
    case DataType::kBool: PutBe(out, x != 0.0 ? 1 : 0, 1); break;
    case DataType::kUint8: PutBe(out, static_cast<uint8_t>(std::llround(x)), 1); break;
    case DataType::kUint32:
    case DataType::kVector6Uint32: PutBe(out, static_cast<uint32_t>(std::llround(x)), 4); break;
    case DataType::kUint64: PutBe(out, static_cast<uint64_t>(std::llround(x)), 8); break;
    case DataType::kInt32:
    case DataType::kVector6Int32:
      PutBe(out, std::bit_cast<uint32_t>(static_cast<int32_t>(std::llround(x))), 4);
      break;
    case DataType::kDouble:
    case DataType::kVector3d:
    case DataType::kVector6d: PutBe(out, std::bit_cast<uint64_t>(x), 8); break;
  }
}

double GetElement(std::span<const uint8_t> in, std::size_t at, DataType t) {
  switch (t) {
    case DataType::kBool:
    case DataType::kUint8: return static_cast<double>(in[at]);
    case DataType::kUint32:
    case DataType::kVector6Uint32: return static_cast<double>(GetBe(in, at, 4));
    case DataType::kUint64: return static_cast<double>(GetBe(in, at, 8));
    case DataType::kInt32:
    case DataType::kVector6Int32: return static_cast<double>(std::bit_cast<int32_t>(static_cast<uint32_t>(GetBe(in, at, 4))));
    case DataType::kDouble:
    case DataType::kVector3d:
    case DataType::kVector6d: return std::bit_cast<double>(GetBe(in, at, 8));
  }
  return 0.0;
}

std::string AsText(std::span<const uint8_t> bytes) { return std::string(bytes.begin(), bytes.end()); }

}  // namespace

std::optional<DataType> ParseDataType(std::string_view name) {
  for (const auto& t : kTypes) {
    if (name == t.name) return t.type;
  }
  return std::nullopt;
}
const char* ToString(DataType type) { return Info(type).name; }
std::size_t ElementCount(DataType type) { return Info(type).count; }
std::size_t WireBytes(DataType type) { return Info(type).count * Info(type).element_bytes; }

Value Scalar(DataType type, double x) {
  Value v;
  v.type = type;
  v.v[0] = x;
  return v;
}
Value Vector6(const std::array<double, 6>& x) {
  Value v;
  v.type = DataType::kVector6d;
  v.v = x;
  return v;
}

std::size_t Recipe::PayloadBytes() const {
  std::size_t n = 1;
  for (DataType t : types) n += WireBytes(t);
  return n;
}
std::optional<std::size_t> Recipe::Find(std::string_view name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  return std::nullopt;
}

std::vector<uint8_t> EncodePackage(PackageType type, std::span<const uint8_t> payload) {
  const std::size_t size = kHeaderBytes + payload.size();
  if (size > kMaxPackageBytes) throw std::invalid_argument("RTDE package of " + std::to_string(size) + " bytes is too large");
  std::vector<uint8_t> out;
  out.reserve(size);
  PutBe(out, size, 2);
  out.push_back(static_cast<uint8_t>(type));
  out.insert(out.end(), payload.begin(), payload.end());
  return out;
}

std::vector<uint8_t> EncodeU16(uint16_t x) {
  std::vector<uint8_t> out;
  PutBe(out, x, 2);
  return out;
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? "," : "") + names[i];
  return s;
}

std::vector<std::string> SplitNames(std::string_view joined) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= joined.size()) {
    const std::size_t comma = joined.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? joined.size() : comma;
    out.emplace_back(joined.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<uint8_t> EncodeSetupOutputs(double frequency_hz, const std::vector<std::string>& names) {
  std::vector<uint8_t> out;
  PutBe(out, std::bit_cast<uint64_t>(frequency_hz), 8);
  const std::string joined = JoinNames(names);
  out.insert(out.end(), joined.begin(), joined.end());
  return out;
}

std::vector<uint8_t> EncodeData(const Recipe& recipe, std::span<const Value> values) {
  if (values.size() != recipe.types.size()) {
    throw std::invalid_argument("RTDE data: " + std::to_string(values.size()) + " values for a recipe of " +
                                std::to_string(recipe.types.size()));
  }
  std::vector<uint8_t> out;
  out.reserve(recipe.PayloadBytes());
  out.push_back(recipe.id);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const DataType t = recipe.types[i];
    if (values[i].type != t) {
      throw std::invalid_argument("RTDE data: " + recipe.names[i] + " is " + ToString(t) + ", given " +
                                  ToString(values[i].type));
    }
    for (std::size_t k = 0; k < ElementCount(t); ++k) PutElement(out, t, values[i].v[k]);
  }
  return out;
}

std::vector<uint8_t> EncodeTextMessage(const TextMessage& m) {
  std::vector<uint8_t> out;
  const std::size_t n = std::min<std::size_t>(m.message.size(), 255), s = std::min<std::size_t>(m.source.size(), 255);
  out.push_back(static_cast<uint8_t>(n));
  out.insert(out.end(), m.message.begin(), m.message.begin() + static_cast<std::ptrdiff_t>(n));
  out.push_back(static_cast<uint8_t>(s));
  out.insert(out.end(), m.source.begin(), m.source.begin() + static_cast<std::ptrdiff_t>(s));
  out.push_back(m.level);
  return out;
}

std::optional<std::string> DecodeSetupReply(std::span<const uint8_t> payload, const std::vector<std::string>& names,
                                            Recipe& out) {
  if (payload.empty()) return "empty setup reply";
  const std::vector<std::string> types = SplitNames(AsText(payload.subspan(1)));
  if (types.size() != names.size()) {
    return "setup reply has " + std::to_string(types.size()) + " types for " + std::to_string(names.size()) +
           " variables";
  }
  Recipe r;
  r.id = payload[0];
  r.names = names;
  std::string unusable;
  for (std::size_t i = 0; i < types.size(); ++i) {
    if (types[i] == "NOT_FOUND" || types[i] == "IN_USE") {
      unusable += (unusable.empty() ? "" : ", ") + names[i] + " " + types[i];
      continue;
    }
    const auto t = ParseDataType(types[i]);
    if (!t) return "setup reply: unknown type '" + types[i] + "' for " + names[i];
    r.types.push_back(*t);
  }
  if (!unusable.empty()) return "recipe refused: " + unusable;
  if (r.id == 0) return "recipe refused (id 0)";
  out = std::move(r);
  return std::nullopt;
}

std::optional<std::string> DecodeData(const Recipe& recipe, std::span<const uint8_t> payload, std::vector<Value>& out) {
  if (payload.size() != recipe.PayloadBytes()) {
    return "data package of " + std::to_string(payload.size()) + " payload bytes, recipe " +
           std::to_string(recipe.id) + " has " + std::to_string(recipe.PayloadBytes());
  }
  if (payload[0] != recipe.id) {
    return "data package for recipe " + std::to_string(payload[0]) + ", expected " + std::to_string(recipe.id);
  }
  out.resize(recipe.types.size());
  std::size_t at = 1;
  for (std::size_t i = 0; i < recipe.types.size(); ++i) {
    const DataType t = recipe.types[i];
    out[i].type = t;
    out[i].v = {};
    const std::size_t eb = Info(t).element_bytes;
    for (std::size_t k = 0; k < ElementCount(t); ++k, at += eb) out[i].v[k] = GetElement(payload, at, t);
  }
  return std::nullopt;
}

std::optional<std::string> DecodeControllerVersion(std::span<const uint8_t> payload, ControllerVersion& out) {
  if (payload.size() != 16) return "controller version reply of " + std::to_string(payload.size()) + " bytes, not 16";
  out = {static_cast<uint32_t>(GetBe(payload, 0, 4)), static_cast<uint32_t>(GetBe(payload, 4, 4)),
         static_cast<uint32_t>(GetBe(payload, 8, 4)), static_cast<uint32_t>(GetBe(payload, 12, 4))};
  return std::nullopt;
}

std::optional<std::string> DecodeAccepted(std::span<const uint8_t> payload, bool& accepted) {
  if (payload.size() != 1) return "reply of " + std::to_string(payload.size()) + " bytes, not 1";
  accepted = payload[0] != 0;
  return std::nullopt;
}

std::optional<std::string> DecodeTextMessage(std::span<const uint8_t> payload, TextMessage& out) {
  std::size_t at = 0;
  auto read_string = [&](std::string& s) {
    if (at >= payload.size()) return false;
    const std::size_t n = payload[at++];
    if (payload.size() - at < n) return false;
    s = AsText(payload.subspan(at, n));
    at += n;
    return true;
  };
  TextMessage m;
  if (!read_string(m.message) || !read_string(m.source) || at + 1 != payload.size()) return "malformed text message";
  m.level = payload[at];
  out = std::move(m);
  return std::nullopt;
}

void PackageReader::Append(std::span<const uint8_t> bytes) {
  if (failed()) return;
  if (start_ > 0 && start_ == buffer_.size()) {
    buffer_.clear();
    start_ = 0;
  } else if (start_ > 65536) {
    buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(start_));
    start_ = 0;
  }
  buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
}

std::optional<Package> PackageReader::Next() {
  if (failed() || buffered() < kHeaderBytes) return std::nullopt;
  const std::span<const uint8_t> b(buffer_.data() + start_, buffered());
  const std::size_t size = GetBe(b, 0, 2);
  if (size < kHeaderBytes || size > kMaxPackageBytes) {
    error_ = "malformed RTDE header: package size " + std::to_string(size) + " (type 0x" +
             [](uint8_t t) { const char* h = "0123456789abcdef"; return std::string{h[t >> 4], h[t & 15]}; }(b[2]) +
             "): framing lost";
    return std::nullopt;
  }
  if (b.size() < size) return std::nullopt;
  Package p;
  p.type = b[2];
  p.payload.assign(b.begin() + kHeaderBytes, b.begin() + static_cast<std::ptrdiff_t>(size));
  start_ += size;
  return p;
}

}  // namespace rockex::rtde
