// Byte-level MCAP serialization shared by the writer, reader, validator and
// recovery: little-endian fields, length-prefixed strings and maps, whole
// records. Parsing throws McapError on content shorter than its fields.
#pragma once

#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "recording/mcap_types.h"

namespace rockex::recording {

// Sizes that do not depend on content.
inline constexpr uint64_t kRecordPrefixBytes = 1 + 8;   // opcode + content length
inline constexpr uint64_t kMessageFixedBytes = 2 + 4 + 8 + 8;
inline constexpr uint64_t kFooterContentBytes = 8 + 8 + 4;
// Chunk content before `records` with compression "": start, end, size, crc,
// compression string (empty), records length.
inline constexpr uint64_t kChunkFixedBytes = 8 + 8 + 8 + 4 + 4 + 8;

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<uint8_t>& out) : out_(out) {}
  void U8(uint8_t v) { out_.push_back(v); }
  void U16(uint16_t v) { Raw(&v, 2); }
  void U32(uint32_t v) { Raw(&v, 4); }
  void U64(uint64_t v) { Raw(&v, 8); }
  void Str(std::string_view s) {
    U32(static_cast<uint32_t>(s.size()));
    Raw(s.data(), s.size());
  }
  void Raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out_.insert(out_.end(), b, b + n);  // little-endian host assumed
  }
  // Starts a record; returns the position of its length field for EndRecord.
  size_t BeginRecord(Opcode op) {
    U8(static_cast<uint8_t>(op));
    size_t at = out_.size();
    U64(0);
    return at;
  }
  void EndRecord(size_t length_at) {
    uint64_t len = out_.size() - length_at - 8;
    std::memcpy(out_.data() + length_at, &len, 8);
  }
  size_t size() const { return out_.size(); }

 private:
  std::vector<uint8_t>& out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const uint8_t> in) : in_(in) {}
  uint8_t U8() { return Fixed<uint8_t>(); }
  uint16_t U16() { return Fixed<uint16_t>(); }
  uint32_t U32() { return Fixed<uint32_t>(); }
  uint64_t U64() { return Fixed<uint64_t>(); }
  std::string Str() {
    auto b = Bytes(U32());
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
  }
  std::span<const uint8_t> Bytes(uint64_t n) {
    Need(n);
    auto s = in_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  size_t pos() const { return pos_; }
  size_t remaining() const { return in_.size() - pos_; }

 private:
  template <typename T>
  T Fixed() {
    Need(sizeof(T));
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void Need(uint64_t n) const {
    if (n > in_.size() - pos_) throw McapError("mcap: record content shorter than its fields");
  }
  std::span<const uint8_t> in_;
  size_t pos_ = 0;
};

// One record found in a byte range: where it starts (relative to the range's
// base offset), its opcode and content.
struct RecordRef {
  uint64_t offset = 0;
  Opcode opcode{};
  std::span<const uint8_t> content;
  uint64_t size() const { return kRecordPrefixBytes + content.size(); }
};

// The record starting at `pos` of `bytes`, or nullopt when fewer bytes remain
// than its prefix or declared length (a truncated record).
std::optional<RecordRef> RecordAt(std::span<const uint8_t> bytes, uint64_t pos);

// Whole records (opcode, length, content).
void AppendHeader(std::vector<uint8_t>& out, std::string_view profile, std::string_view library);
void AppendSchema(std::vector<uint8_t>& out, const Schema& s);
void AppendChannel(std::vector<uint8_t>& out, const Channel& c);
void AppendMessage(std::vector<uint8_t>& out, uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                   uint64_t publish_time_ns, std::span<const uint8_t> data);
void AppendMessageIndex(std::vector<uint8_t>& out, uint16_t channel_id,
                        const std::vector<std::pair<uint64_t, uint64_t>>& time_offset);
void AppendChunkIndex(std::vector<uint8_t>& out, const ChunkIndex& c);
void AppendStatistics(std::vector<uint8_t>& out, const Statistics& s);
void AppendSummaryOffset(std::vector<uint8_t>& out, Opcode group, uint64_t start, uint64_t length);
void AppendDataEnd(std::vector<uint8_t>& out, uint32_t data_section_crc);
void AppendFooter(std::vector<uint8_t>& out, uint64_t summary_start, uint64_t summary_offset_start,
                  uint32_t summary_crc);

// Record contents (without opcode and length). Throw McapError when short.
struct HeaderRecord {
  std::string profile;
  std::string library;
};
struct ChunkRecord {
  uint64_t message_start_time_ns = 0;
  uint64_t message_end_time_ns = 0;
  uint64_t uncompressed_size = 0;
  uint32_t uncompressed_crc = 0;
  std::string compression;
  std::span<const uint8_t> records;
};
struct MessageIndexRecord {
  uint16_t channel_id = 0;
  std::vector<std::pair<uint64_t, uint64_t>> entries;  // (log_time, offset in chunk records)
};
struct SummaryOffsetRecord {
  Opcode group_opcode{};
  uint64_t group_start = 0;
  uint64_t group_length = 0;
};
struct FooterRecord {
  uint64_t summary_start = 0;
  uint64_t summary_offset_start = 0;
  uint32_t summary_crc = 0;
};

HeaderRecord ParseHeader(std::span<const uint8_t> content);
Schema ParseSchema(std::span<const uint8_t> content);
Channel ParseChannel(std::span<const uint8_t> content);
// `data` of the result points into `content`.
MessageView ParseMessage(std::span<const uint8_t> content);
ChunkRecord ParseChunk(std::span<const uint8_t> content);
MessageIndexRecord ParseMessageIndex(std::span<const uint8_t> content);
ChunkIndex ParseChunkIndex(std::span<const uint8_t> content);
Statistics ParseStatistics(std::span<const uint8_t> content);
SummaryOffsetRecord ParseSummaryOffset(std::span<const uint8_t> content);
uint32_t ParseDataEnd(std::span<const uint8_t> content);
FooterRecord ParseFooter(std::span<const uint8_t> content);

}  // namespace rockex::recording
