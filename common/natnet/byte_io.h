// Little-endian byte reading and writing for the NatNet codec. The reader
// never reads past its span: every Read* returns false instead.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace rockex::natnet::detail {

class ByteReader {
 public:
  // `base_offset` is added to offset() so errors can name datagram offsets.
  explicit ByteReader(std::span<const uint8_t> bytes, std::size_t base_offset = 0)
      : bytes_(bytes), base_offset_(base_offset) {}

  std::size_t offset() const { return base_offset_ + pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }

  bool ReadU16(uint16_t& out) {
    if (remaining() < 2) return false;
    out = static_cast<uint16_t>(bytes_[pos_] | (bytes_[pos_ + 1] << 8));
    pos_ += 2;
    return true;
  }
  bool ReadU32(uint32_t& out) {
    if (remaining() < 4) return false;
    out = static_cast<uint32_t>(bytes_[pos_]) | (static_cast<uint32_t>(bytes_[pos_ + 1]) << 8) |
          (static_cast<uint32_t>(bytes_[pos_ + 2]) << 16) | (static_cast<uint32_t>(bytes_[pos_ + 3]) << 24);
    pos_ += 4;
    return true;
  }
  bool ReadI32(int32_t& out) {
    uint32_t u = 0;
    if (!ReadU32(u)) return false;
    out = std::bit_cast<int32_t>(u);
    return true;
  }
  bool ReadU64(uint64_t& out) {
    uint32_t lo = 0;
    uint32_t hi = 0;
    if (remaining() < 8) return false;
    ReadU32(lo);
    ReadU32(hi);
    out = (static_cast<uint64_t>(hi) << 32) | lo;
    return true;
  }
  bool ReadF32(float& out) {
    uint32_t u = 0;
    if (!ReadU32(u)) return false;
    out = std::bit_cast<float>(u);
    return true;
  }
  bool ReadF64(double& out) {
    uint64_t u = 0;
    if (!ReadU64(u)) return false;
    out = std::bit_cast<double>(u);
    return true;
  }
  bool Skip(std::size_t n) {
    if (remaining() < n) return false;
    pos_ += n;
    return true;
  }
  // NUL-terminated string of at most max_bytes including the NUL. Returns the
  // string without its NUL; false (and does not advance) when no NUL is found
  // within min(max_bytes, remaining()).
  bool ReadCString(std::size_t max_bytes, std::string_view& out) {
    const std::size_t limit = remaining() < max_bytes ? remaining() : max_bytes;
    for (std::size_t i = 0; i < limit; ++i) {
      if (bytes_[pos_ + i] == 0) {
        out = std::string_view(reinterpret_cast<const char*>(bytes_.data() + pos_), i);
        pos_ += i + 1;
        return true;
      }
    }
    return false;
  }

 private:
  std::span<const uint8_t> bytes_;
  std::size_t base_offset_ = 0;
  std::size_t pos_ = 0;
};

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}

  std::size_t size() const { return out_.size(); }
  void U16(uint16_t v) {
    out_.push_back(static_cast<uint8_t>(v));
    out_.push_back(static_cast<uint8_t>(v >> 8));
  }
  void U32(uint32_t v) {
    for (int shift = 0; shift < 32; shift += 8) out_.push_back(static_cast<uint8_t>(v >> shift));
  }
  void I32(int32_t v) { U32(std::bit_cast<uint32_t>(v)); }
  void U64(uint64_t v) {
    for (int shift = 0; shift < 64; shift += 8) out_.push_back(static_cast<uint8_t>(v >> shift));
  }
  void F32(float v) { U32(std::bit_cast<uint32_t>(v)); }
  void F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
  // Overwrites 4 bytes at `at` (a placeholder written earlier).
  void PatchU32(std::size_t at, uint32_t v) {
    for (int i = 0; i < 4; ++i) out_[at + i] = static_cast<uint8_t>(v >> (8 * i));
  }
  void PatchU16(std::size_t at, uint16_t v) {
    out_[at] = static_cast<uint8_t>(v);
    out_[at + 1] = static_cast<uint8_t>(v >> 8);
  }

 private:
  std::vector<uint8_t>& out_;
};

}  // namespace rockex::natnet::detail
