// MCAP record serialization (spec "Serialization" section).
#include "recording/mcap_encoding.h"

namespace rockex::recording {
namespace {

void StrMap(ByteWriter& w, const std::map<std::string, std::string>& m) {
  uint32_t len = 0;
  for (const auto& [k, v] : m) len += static_cast<uint32_t>(8 + k.size() + v.size());
  w.U32(len);
  for (const auto& [k, v] : m) {
    w.Str(k);
    w.Str(v);
  }
}

void U16U64Map(ByteWriter& w, const std::map<uint16_t, uint64_t>& m) {
  w.U32(static_cast<uint32_t>(m.size() * 10));
  for (const auto& [k, v] : m) {
    w.U16(k);
    w.U64(v);
  }
}

std::map<std::string, std::string> ReadStrMap(ByteReader& r) {
  ByteReader m(r.Bytes(r.U32()));
  std::map<std::string, std::string> out;
  while (m.remaining() > 0) {
    std::string k = m.Str();
    out[k] = m.Str();
  }
  return out;
}

std::map<uint16_t, uint64_t> ReadU16U64Map(ByteReader& r) {
  ByteReader m(r.Bytes(r.U32()));
  std::map<uint16_t, uint64_t> out;
  while (m.remaining() > 0) {
    uint16_t k = m.U16();
    out[k] = m.U64();
  }
  return out;
}

}  // namespace

std::optional<RecordRef> RecordAt(std::span<const uint8_t> bytes, uint64_t pos) {
  if (pos > bytes.size() || bytes.size() - pos < kRecordPrefixBytes) return std::nullopt;
  uint64_t len;
  std::memcpy(&len, bytes.data() + pos + 1, 8);
  if (len > bytes.size() - pos - kRecordPrefixBytes) return std::nullopt;
  return RecordRef{pos, static_cast<Opcode>(bytes[pos]), bytes.subspan(pos + kRecordPrefixBytes, len)};
}

void AppendHeader(std::vector<uint8_t>& out, std::string_view profile, std::string_view library) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kHeader);
  w.Str(profile);
  w.Str(library);
  w.EndRecord(at);
}

void AppendSchema(std::vector<uint8_t>& out, const Schema& s) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kSchema);
  w.U16(s.id);
  w.Str(s.name);
  w.Str(s.encoding);
  w.Str(s.data);
  w.EndRecord(at);
}

void AppendChannel(std::vector<uint8_t>& out, const Channel& c) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kChannel);
  w.U16(c.id);
  w.U16(c.schema_id);
  w.Str(c.topic);
  w.Str(c.message_encoding);
  StrMap(w, c.metadata);
  w.EndRecord(at);
}

void AppendMessage(std::vector<uint8_t>& out, uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                   uint64_t publish_time_ns, std::span<const uint8_t> data) {
  ByteWriter w(out);
  w.U8(static_cast<uint8_t>(Opcode::kMessage));
  w.U64(kMessageFixedBytes + data.size());
  w.U16(channel_id);
  w.U32(sequence);
  w.U64(log_time_ns);
  w.U64(publish_time_ns);
  w.Raw(data.data(), data.size());
}

void AppendMessageIndex(std::vector<uint8_t>& out, uint16_t channel_id,
                        const std::vector<std::pair<uint64_t, uint64_t>>& time_offset) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kMessageIndex);
  w.U16(channel_id);
  w.U32(static_cast<uint32_t>(time_offset.size() * 16));
  for (const auto& [t, o] : time_offset) {
    w.U64(t);
    w.U64(o);
  }
  w.EndRecord(at);
}

void AppendChunkIndex(std::vector<uint8_t>& out, const ChunkIndex& c) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kChunkIndex);
  w.U64(c.message_start_time_ns);
  w.U64(c.message_end_time_ns);
  w.U64(c.chunk_start_offset);
  w.U64(c.chunk_length);
  U16U64Map(w, c.message_index_offsets);
  w.U64(c.message_index_length);
  w.Str(c.compression);
  w.U64(c.compressed_size);
  w.U64(c.uncompressed_size);
  w.EndRecord(at);
}

void AppendStatistics(std::vector<uint8_t>& out, const Statistics& s) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kStatistics);
  w.U64(s.message_count);
  w.U16(s.schema_count);
  w.U32(s.channel_count);
  w.U32(s.attachment_count);
  w.U32(s.metadata_count);
  w.U32(s.chunk_count);
  w.U64(s.message_start_time_ns);
  w.U64(s.message_end_time_ns);
  U16U64Map(w, s.channel_message_counts);
  w.EndRecord(at);
}

void AppendSummaryOffset(std::vector<uint8_t>& out, Opcode group, uint64_t start, uint64_t length) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kSummaryOffset);
  w.U8(static_cast<uint8_t>(group));
  w.U64(start);
  w.U64(length);
  w.EndRecord(at);
}

void AppendDataEnd(std::vector<uint8_t>& out, uint32_t data_section_crc) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kDataEnd);
  w.U32(data_section_crc);
  w.EndRecord(at);
}

void AppendFooter(std::vector<uint8_t>& out, uint64_t summary_start, uint64_t summary_offset_start,
                  uint32_t summary_crc) {
  ByteWriter w(out);
  size_t at = w.BeginRecord(Opcode::kFooter);
  w.U64(summary_start);
  w.U64(summary_offset_start);
  w.U32(summary_crc);
  w.EndRecord(at);
}

HeaderRecord ParseHeader(std::span<const uint8_t> content) {
  ByteReader r(content);
  HeaderRecord h;
  h.profile = r.Str();
  h.library = r.Str();
  return h;
}

Schema ParseSchema(std::span<const uint8_t> content) {
  ByteReader r(content);
  Schema s;
  s.id = r.U16();
  s.name = r.Str();
  s.encoding = r.Str();
  s.data = r.Str();
  return s;
}

Channel ParseChannel(std::span<const uint8_t> content) {
  ByteReader r(content);
  Channel c;
  c.id = r.U16();
  c.schema_id = r.U16();
  c.topic = r.Str();
  c.message_encoding = r.Str();
  c.metadata = ReadStrMap(r);
  return c;
}

MessageView ParseMessage(std::span<const uint8_t> content) {
  ByteReader r(content);
  MessageView m;
  m.channel_id = r.U16();
  m.sequence = r.U32();
  m.log_time_ns = r.U64();
  m.publish_time_ns = r.U64();
  m.data = content.subspan(r.pos());
  return m;
}

ChunkRecord ParseChunk(std::span<const uint8_t> content) {
  ByteReader r(content);
  ChunkRecord c;
  c.message_start_time_ns = r.U64();
  c.message_end_time_ns = r.U64();
  c.uncompressed_size = r.U64();
  c.uncompressed_crc = r.U32();
  c.compression = r.Str();
  c.records = r.Bytes(r.U64());
  return c;
}

MessageIndexRecord ParseMessageIndex(std::span<const uint8_t> content) {
  ByteReader r(content);
  MessageIndexRecord m;
  m.channel_id = r.U16();
  uint32_t len = r.U32();
  if (len % 16 != 0) throw McapError("mcap: message index length not a multiple of 16");
  ByteReader e(r.Bytes(len));
  m.entries.reserve(len / 16);
  while (e.remaining() > 0) {
    uint64_t t = e.U64();
    m.entries.emplace_back(t, e.U64());
  }
  return m;
}

ChunkIndex ParseChunkIndex(std::span<const uint8_t> content) {
  ByteReader r(content);
  ChunkIndex c;
  c.message_start_time_ns = r.U64();
  c.message_end_time_ns = r.U64();
  c.chunk_start_offset = r.U64();
  c.chunk_length = r.U64();
  c.message_index_offsets = ReadU16U64Map(r);
  c.message_index_length = r.U64();
  c.compression = r.Str();
  c.compressed_size = r.U64();
  c.uncompressed_size = r.U64();
  return c;
}

Statistics ParseStatistics(std::span<const uint8_t> content) {
  ByteReader r(content);
  Statistics s;
  s.message_count = r.U64();
  s.schema_count = r.U16();
  s.channel_count = r.U32();
  s.attachment_count = r.U32();
  s.metadata_count = r.U32();
  s.chunk_count = r.U32();
  s.message_start_time_ns = r.U64();
  s.message_end_time_ns = r.U64();
  s.channel_message_counts = ReadU16U64Map(r);
  return s;
}

SummaryOffsetRecord ParseSummaryOffset(std::span<const uint8_t> content) {
  ByteReader r(content);
  SummaryOffsetRecord s;
  s.group_opcode = static_cast<Opcode>(r.U8());
  s.group_start = r.U64();
  s.group_length = r.U64();
  return s;
}

uint32_t ParseDataEnd(std::span<const uint8_t> content) {
  ByteReader r(content);
  return r.U32();
}

FooterRecord ParseFooter(std::span<const uint8_t> content) {
  ByteReader r(content);
  FooterRecord f;
  f.summary_start = r.U64();
  f.summary_offset_start = r.U64();
  f.summary_crc = r.U32();
  return f;
}

}  // namespace rockex::recording
