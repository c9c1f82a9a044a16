// Salvaging scan over MCAP records.
#include "recording/mcap_scan.h"

#include <algorithm>
#include <cstring>

#include "recording/crc32.h"
#include "util/quote.h"

namespace rockex::recording {
namespace {

// Visits the records inside [begin, end) of `file` (a chunk's records);
// returns false when it stopped early on an incomplete or malformed record.
bool ScanChunkRecords(std::span<const uint8_t> file, uint64_t begin, uint64_t end, const ScanVisitor& v,
                      ScanResult& result) {
  auto region = file.subspan(0, end);
  uint64_t pos = begin;
  while (pos < end) {
    auto rec = RecordAt(region, pos);
    if (!rec) return false;
    try {
      switch (rec->opcode) {
        case Opcode::kSchema:
          if (v.on_schema) v.on_schema(ParseSchema(rec->content));
          break;
        case Opcode::kChannel:
          if (v.on_channel) v.on_channel(ParseChannel(rec->content));
          break;
        case Opcode::kMessage: {
          MessageView m = ParseMessage(rec->content);
          m.file_offset = pos;
          m.record_size = rec->size();
          if (v.on_message) v.on_message(m);
          break;
        }
        default:
          result.warnings.push_back("record with opcode " + std::to_string(static_cast<int>(rec->opcode)) +
                                    " inside a chunk at offset " + std::to_string(pos));
          return false;
      }
    } catch (const McapError& e) {
      result.warnings.push_back(std::string(e.what()) + " at offset " + std::to_string(pos));
      return false;
    }
    pos += rec->size();
    result.end_offset = pos;
  }
  return true;
}

// A chunk whose record does not fit in the file (still open or cut short):
// use whatever complete records its data holds.
void SalvageChunk(std::span<const uint8_t> file, uint64_t pos, const ScanVisitor& v, ScanResult& result) {
  constexpr uint64_t kCompressionLenAt = kRecordPrefixBytes + 8 + 8 + 8 + 4;
  if (file.size() - pos < kCompressionLenAt + 4) return;
  uint32_t compression_len;
  std::memcpy(&compression_len, file.data() + pos + kCompressionLenAt, 4);
  if (compression_len != 0) {
    result.warnings.push_back("cut chunk at offset " + std::to_string(pos) + " is compressed or malformed");
    return;
  }
  const uint64_t records_begin = pos + kCompressionLenAt + 4 + 8;
  if (file.size() < records_begin) return;
  uint64_t records_len;
  std::memcpy(&records_len, file.data() + records_begin - 8, 8);
  uint64_t end = file.size();
  if (records_len != ~uint64_t{0} && records_len < end - records_begin) end = records_begin + records_len;
  ++result.chunks_salvaged;
  ScanChunkRecords(file, records_begin, end, v, result);
}

}  // namespace

ScanResult ScanMcap(std::span<const uint8_t> file, const ScanVisitor& v) {
  ScanResult result;
  const size_t magic_len = std::min<size_t>(file.size(), sizeof kMcapMagic);
  if (std::memcmp(file.data(), kMcapMagic, magic_len) != 0) throw McapError("mcap: not an MCAP file (bad magic)");
  if (file.size() < sizeof kMcapMagic) return result;
  result.end_offset = sizeof kMcapMagic;
  auto header = RecordAt(file, sizeof kMcapMagic);
  if (!header) return result;
  if (header->opcode != Opcode::kHeader) throw McapError("mcap: first record is not a Header");
  result.header = ParseHeader(header->content);
  uint64_t pos = sizeof kMcapMagic + header->size();
  result.end_offset = pos;

  while (pos < file.size()) {
    auto rec = RecordAt(file, pos);
    if (!rec) {
      if (static_cast<Opcode>(file[pos]) == Opcode::kChunk) SalvageChunk(file, pos, v, result);
      return result;
    }
    try {
      switch (rec->opcode) {
        case Opcode::kSchema:
          if (v.on_schema) v.on_schema(ParseSchema(rec->content));
          break;
        case Opcode::kChannel:
          if (v.on_channel) v.on_channel(ParseChannel(rec->content));
          break;
        case Opcode::kMessage: {
          MessageView m = ParseMessage(rec->content);
          m.file_offset = pos;
          m.record_size = rec->size();
          if (v.on_message) v.on_message(m);
          break;
        }
        case Opcode::kChunk: {
          ChunkRecord c = ParseChunk(rec->content);
          if (!c.compression.empty()) {
            result.warnings.push_back("skipped chunk with unsupported compression " +
                                      util::QuotePrefix(c.compression) + " at offset " + std::to_string(pos));
            break;
          }
          if (c.uncompressed_crc != 0 && Crc32(c.records) != c.uncompressed_crc) {
            result.warnings.push_back("chunk CRC mismatch at offset " + std::to_string(pos));
          }
          const uint64_t begin = static_cast<uint64_t>(c.records.data() - file.data());
          if (!ScanChunkRecords(file, begin, begin + c.records.size(), v, result)) return result;
          ++result.chunks_complete;
          break;
        }
        case Opcode::kDataEnd:
          result.reached_data_end = true;
          result.end_offset = pos + rec->size();
          return result;
        case Opcode::kFooter:
        case Opcode::kHeader:
          return result;  // no Data End (files of other writers): the data section ended
        default:
          if (file[pos] == 0) {
            result.warnings.push_back("invalid opcode 0 at offset " + std::to_string(pos));
            return result;
          }
          break;  // index, attachment, metadata or extension records: not needed for messages
      }
    } catch (const McapError& e) {
      result.warnings.push_back(std::string(e.what()) + " at offset " + std::to_string(pos));
      return result;
    }
    pos += rec->size();
    result.end_offset = pos;
  }
  return result;
}

}  // namespace rockex::recording
