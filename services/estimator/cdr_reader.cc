// A minimal CDR reader for @final structs of primitives and bounded strings.
#include "estimator/cdr_reader.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <string>
#include <type_traits>

namespace rockex::estimator {
namespace {

class Cursor {
 public:
  explicit Cursor(std::span<const uint8_t> bytes) : bytes_(bytes) {
    if (bytes.size() < 4) throw CdrError("CDR: shorter than the encapsulation header");
    const uint16_t id = static_cast<uint16_t>(bytes[0] << 8 | bytes[1]);
    switch (id) {
      case 0x0000: little_ = false; max_align_ = 8; break;
      case 0x0001: little_ = true; max_align_ = 8; break;
      case 0x0006: little_ = false; max_align_ = 4; break;
      case 0x0007: little_ = true; max_align_ = 4; break;
      default: throw CdrError("CDR: unsupported encapsulation 0x" + std::to_string(id));
    }
    pos_ = 4;
  }

  template <class T>
  T Read() {
    static_assert(std::is_trivially_copyable_v<T>);
    Align(std::min<std::size_t>(sizeof(T), max_align_));
    Need(sizeof(T));
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    if (little_ != (std::endian::native == std::endian::little)) std::reverse(raw, raw + sizeof(T));
    T v;
    std::memcpy(&v, raw, sizeof(T));
    return v;
  }
  bool ReadBool() { return Read<uint8_t>() != 0; }
  template <std::size_t N>
  void ReadString(char (&dst)[N]) {
    const uint32_t len = Read<uint32_t>();  // includes the terminating NUL
    Need(len);
    if (len == 0) {
      dst[0] = '\0';
      return;
    }
    if (len - 1 > N - 1) throw CdrError("CDR: string longer than its bound");
    std::memcpy(dst, bytes_.data() + pos_, len - 1);
    dst[len - 1] = '\0';
    pos_ += len;
  }

 private:
  void Align(std::size_t a) {
    const std::size_t off = pos_ - 4;
    pos_ += (a - off % a) % a;
  }
  void Need(std::size_t n) const {
    if (pos_ + n > bytes_.size()) throw CdrError("CDR: truncated sample");
  }
  std::span<const uint8_t> bytes_;
  std::size_t pos_ = 0;
  bool little_ = true;
  std::size_t max_align_ = 8;
};

}  // namespace

void DecodeCdr(std::span<const uint8_t> bytes, rockex_RockPose& out) {
  Cursor c(bytes);
  std::memset(&out, 0, sizeof out);
  out.body_id = c.Read<int32_t>();
  out.stamp_ns = c.Read<int64_t>();
  out.frame_number = c.Read<uint64_t>();
  out.x_m = c.Read<double>();
  out.z_m = c.Read<double>();
  out.theta_rad = c.Read<double>();
  out.mean_error_m = c.Read<double>();
  out.tracking_valid = c.ReadBool();
}

void DecodeCdr(std::span<const uint8_t> bytes, rockex_BucketState& out) {
  Cursor c(bytes);
  std::memset(&out, 0, sizeof out);
  out.stamp_ns = c.Read<int64_t>();
  out.x_m = c.Read<double>();
  out.z_m = c.Read<double>();
  out.theta_rad = c.Read<double>();
  out.vx_mps = c.Read<double>();
  out.vz_mps = c.Read<double>();
  out.omega_radps = c.Read<double>();
  out.mode = static_cast<rockex_BucketMode>(c.Read<int32_t>());
  out.active_command_id = c.Read<uint64_t>();
  out.last_completed_command_id = c.Read<uint64_t>();
  out.last_rejected_command_id = c.Read<uint64_t>();
  c.ReadString(out.reason);
}

void DecodeCdr(std::span<const uint8_t> bytes, rockex_BucketCommand& out) {
  Cursor c(bytes);
  std::memset(&out, 0, sizeof out);
  out.command_id = c.Read<uint64_t>();
  out.kind = static_cast<rockex_CommandKind>(c.Read<int32_t>());
  out.dx_m = c.Read<double>();
  out.dz_m = c.Read<double>();
  out.dtheta_rad = c.Read<double>();
  out.duration_s = c.Read<double>();
  out.issued_ns = c.Read<int64_t>();
  c.ReadString(out.source);
}

void DecodeCdr(std::span<const uint8_t> bytes, rockex_EpisodeEvent& out) {
  Cursor c(bytes);
  std::memset(&out, 0, sizeof out);
  out.episode = c.Read<uint32_t>();
  out.kind = static_cast<rockex_EpisodeEventKind>(c.Read<int32_t>());
  out.stamp_ns = c.Read<int64_t>();
  c.ReadString(out.scenario);
  c.ReadString(out.rock_id);
  out.rock_length_m = c.Read<double>();
  out.seed = c.Read<uint64_t>();
  c.ReadString(out.outcome);
}

}  // namespace rockex::estimator
