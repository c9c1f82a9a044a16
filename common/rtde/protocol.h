// The RTDE wire format (Universal Robots' "Real-Time Data Exchange (RTDE)
// guide", protocol version 2), without sockets, so it is unit-tested alone.
//
// Every package: uint16 size (whole package, header included), uint8 type,
// payload; all numbers big-endian, doubles IEEE-754. Types and payloads:
//   'V' REQUEST_PROTOCOL_VERSION  client: uint16 version     server: uint8 accepted
//   'v' GET_URCONTROL_VERSION     client: -                  server: uint32 major, minor, bugfix, build
//   'M' TEXT_MESSAGE (v2)         uint8 n, n chars message, uint8 m, m chars source, uint8 level
//   'O' CONTROL_PACKAGE_SETUP_OUTPUTS  client: double frequency_hz, "name,name,..."
//                                      server: uint8 recipe id, "TYPE,TYPE,..."
//   'I' CONTROL_PACKAGE_SETUP_INPUTS   client: "name,name,..."  server: uint8 recipe id, "TYPE,..."
//   'S' CONTROL_PACKAGE_START     client: -                  server: uint8 accepted
//   'P' CONTROL_PACKAGE_PAUSE     client: -                  server: uint8 accepted
//   'U' DATA_PACKAGE              uint8 recipe id, the recipe's fields in order
// A setup reply names NOT_FOUND for an unknown variable and IN_USE for an
// input another client (or a fieldbus) already writes; the recipe is then
// unusable (its id may be 0).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace rockex::rtde {

inline constexpr uint16_t kDefaultPort = 30004;
inline constexpr uint16_t kProtocolVersion = 2;
inline constexpr std::size_t kHeaderBytes = 3;
// Larger than any package the controller sends (the guide: at most 2048
// bytes per recipe); a header announcing more means the framing is lost.
inline constexpr std::size_t kMaxPackageBytes = 4096;

enum class PackageType : uint8_t {
  kRequestProtocolVersion = 'V',
  kGetUrcontrolVersion = 'v',
  kTextMessage = 'M',
  kDataPackage = 'U',
  kSetupOutputs = 'O',
  kSetupInputs = 'I',
  kStart = 'S',
  kPause = 'P',
};

enum class DataType { kBool, kUint8, kUint32, kUint64, kInt32, kDouble, kVector3d, kVector6d, kVector6Int32, kVector6Uint32 };
// "BOOL", "UINT8", ..., "VECTOR6UINT32" (the guide's names); nullopt otherwise.
std::optional<DataType> ParseDataType(std::string_view name);
const char* ToString(DataType type);
std::size_t ElementCount(DataType type);  // 1, 3 or 6
std::size_t WireBytes(DataType type);

// One field's value: ElementCount(type) numbers, held as doubles (exact for
// every integer below 2^53; RTDE's UINT64 values above that lose precision).
struct Value {
  DataType type = DataType::kDouble;
  std::array<double, 6> v{};
  double scalar() const { return v[0]; }
};
Value Scalar(DataType type, double x);
Value Vector6(const std::array<double, 6>& x);

// A negotiated recipe: the variables asked for and the types the server gave.
struct Recipe {
  uint8_t id = 0;
  std::vector<std::string> names;
  std::vector<DataType> types;
  std::size_t PayloadBytes() const;  // recipe id byte included
  // Index of `name`; nullopt when absent.
  std::optional<std::size_t> Find(std::string_view name) const;
};

struct ControllerVersion {
  uint32_t major = 0, minor = 0, bugfix = 0, build = 0;
};

struct TextMessage {
  std::string message;
  std::string source;
  uint8_t level = 0;  // 0 exception, 1 error, 2 warning, 3 info
};

// --- encoding (both sides) ---
std::vector<uint8_t> EncodePackage(PackageType type, std::span<const uint8_t> payload = {});
std::vector<uint8_t> EncodeU16(uint16_t x);
// "a,b,c".
std::string JoinNames(const std::vector<std::string>& names);
std::vector<std::string> SplitNames(std::string_view joined);
// SETUP_OUTPUTS request payload.
std::vector<uint8_t> EncodeSetupOutputs(double frequency_hz, const std::vector<std::string>& names);
// DATA_PACKAGE payload for `recipe`: throws std::invalid_argument when the
// values do not match its types.
std::vector<uint8_t> EncodeData(const Recipe& recipe, std::span<const Value> values);
std::vector<uint8_t> EncodeTextMessage(const TextMessage& m);

// --- decoding: std::nullopt on success, else a one-line reason ---
// A setup reply for `names`: the recipe, or the reason it is unusable.
std::optional<std::string> DecodeSetupReply(std::span<const uint8_t> payload, const std::vector<std::string>& names,
                                            Recipe& out);
std::optional<std::string> DecodeData(const Recipe& recipe, std::span<const uint8_t> payload, std::vector<Value>& out);
std::optional<std::string> DecodeControllerVersion(std::span<const uint8_t> payload, ControllerVersion& out);
std::optional<std::string> DecodeAccepted(std::span<const uint8_t> payload, bool& accepted);
std::optional<std::string> DecodeTextMessage(std::span<const uint8_t> payload, TextMessage& out);

struct Package {
  uint8_t type = 0;  // a PackageType, or an unknown byte from the peer
  std::vector<uint8_t> payload;
};

// Cuts a TCP byte stream into packages. A header announcing fewer than 3 or
// more than kMaxPackageBytes bytes loses the framing for good: Next()
// returns nullopt from then on and error() says why (the caller reconnects).
class PackageReader {
 public:
  void Append(std::span<const uint8_t> bytes);
  // The next complete package; nullopt when none is complete yet or the framing is lost.
  std::optional<Package> Next();
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  std::size_t buffered() const { return buffer_.size() - start_; }

 private:
  std::vector<uint8_t> buffer_;
  std::size_t start_ = 0;
  std::string error_;
};

}  // namespace rockex::rtde
