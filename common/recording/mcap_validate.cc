// Validate: one strict pass over the data section, then the summary.
#include "recording/mcap_validate.h"

#include <algorithm>
#include <cstring>
#include <optional>
#include <set>

#include "recording/crc32.h"
#include "recording/mapped_file.h"
#include "recording/mcap_encoding.h"
#include "util/quote.h"

namespace rockex::recording {
namespace {

class Validator {
 public:
  explicit Validator(std::span<const uint8_t> bytes) : b_(bytes) {}

  ValidationReport Run() {
    r_.file_bytes = b_.size();
    try {
      if (CheckFrame()) {
        ScanData();
        CheckSummary();
      }
    } catch (const McapError& e) {
      Error(std::string("malformed record: ") + e.what());
    }
    r_.schemas = schemas_;
    r_.channels = channels_;
    r_.schema_count = schemas_.size();
    r_.channel_count = channels_.size();
    r_.chunk_count = chunks_.size();
    return r_;
  }

 private:
  struct ChunkSeen {
    ChunkIndex expected;  // as a Chunk Index for it must read
  };

  void Error(std::string e) { r_.errors.push_back(std::move(e)); }
  static std::string At(uint64_t off) { return " at offset " + std::to_string(off); }

  bool CheckFrame() {
    constexpr size_t m = sizeof kMcapMagic;
    if (b_.size() < m || std::memcmp(b_.data(), kMcapMagic, m) != 0) {
      Error("missing leading magic");
      return false;
    }
    auto h = RecordAt(b_, m);
    if (!h || h->opcode != Opcode::kHeader) {
      Error("first record is not a complete Header");
      return false;
    }
    ParseHeader(h->content);
    const uint64_t footer_len = kRecordPrefixBytes + kFooterContentBytes;
    data_begin_ = m + h->size();
    if (b_.size() < 2 * m + h->size() + footer_len ||
        std::memcmp(b_.data() + b_.size() - m, kMcapMagic, m) != 0) {
      Error("missing trailing magic (file truncated?)");
      // Still check and count the data section, up to where it breaks off.
      footer_at_ = b_.size();
      return true;
    }
    footer_at_ = b_.size() - m - footer_len;
    auto f = RecordAt(b_, footer_at_);
    if (!f || f->opcode != Opcode::kFooter || f->content.size() != kFooterContentBytes) {
      Error("no Footer before the trailing magic");
      return false;
    }
    footer_ = ParseFooter(f->content);
    has_footer_ = true;
    return true;
  }

  void ScanData() {
    uint64_t pos = data_begin_;
    while (true) {
      if (pos >= footer_at_) {
        Error("no Data End record");
        return;
      }
      auto rec = RecordAt(b_.subspan(0, footer_at_), pos);
      if (!rec) {
        Error("incomplete record" + At(pos));
        return;
      }
      switch (rec->opcode) {
        case Opcode::kSchema:
          Define(ParseSchema(rec->content), pos);
          break;
        case Opcode::kChannel:
          Define(ParseChannel(rec->content), pos);
          break;
        case Opcode::kMessage:
          CountMessage(ParseMessage(rec->content), pos);
          break;
        case Opcode::kChunk:
          pos = CheckChunk(pos, *rec);
          continue;
        case Opcode::kMessageIndex:
          Error("Message Index not directly after a chunk" + At(pos));
          break;
        case Opcode::kDataEnd: {
          uint32_t crc = ParseDataEnd(rec->content);
          if (crc != 0 && crc != Crc32(b_.subspan(0, pos))) Error("Data End CRC mismatch" + At(pos));
          data_end_after_ = pos + rec->size();
          return;
        }
        case Opcode::kHeader:
        case Opcode::kFooter:
        case Opcode::kChunkIndex:
        case Opcode::kStatistics:
        case Opcode::kSummaryOffset:
        case Opcode::kAttachmentIndex:
        case Opcode::kMetadataIndex:
          Error("record with opcode " + std::to_string(static_cast<int>(rec->opcode)) +
                " not allowed in the data section" + At(pos));
          break;
        default:
          if (static_cast<uint8_t>(rec->opcode) == 0) Error("invalid opcode 0" + At(pos));
          break;
      }
      pos += rec->size();
    }
  }

  void Define(const Schema& s, uint64_t pos) {
    if (s.id == 0) {
      Error("Schema with id 0" + At(pos));
      return;
    }
    auto [it, fresh] = schemas_.emplace(s.id, s);
    if (!fresh && !(it->second == s)) Error("two different Schemas with id " + std::to_string(s.id) + At(pos));
  }

  void Define(const Channel& c, uint64_t pos) {
    if (c.schema_id != 0 && schemas_.count(c.schema_id) == 0) {
      Error("Channel " + c.topic + " refers to schema " + std::to_string(c.schema_id) + " not defined before it" +
            At(pos));
    }
    auto [it, fresh] = channels_.emplace(c.id, c);
    if (!fresh && !(it->second == c)) Error("two different Channels with id " + std::to_string(c.id) + At(pos));
    r_.channel_message_counts.emplace(c.id, 0);
  }

  void CountMessage(const MessageView& m, uint64_t pos) {
    if (channels_.count(m.channel_id) == 0) {
      Error("Message on channel " + std::to_string(m.channel_id) + " not defined before it" + At(pos));
    }
    if (r_.message_count == 0) r_.message_start_time_ns = r_.message_end_time_ns = m.log_time_ns;
    r_.message_start_time_ns = std::min(r_.message_start_time_ns, m.log_time_ns);
    r_.message_end_time_ns = std::max(r_.message_end_time_ns, m.log_time_ns);
    ++r_.message_count;
    ++r_.channel_message_counts[m.channel_id];
  }

  // Checks one chunk and the Message Indexes after it; returns the offset
  // of the next record.
  uint64_t CheckChunk(uint64_t pos, const RecordRef& rec) {
    ChunkRecord c = ParseChunk(rec.content);
    const uint64_t records_at = static_cast<uint64_t>(c.records.data() - b_.data());
    if (records_at + c.records.size() != pos + rec.size()) Error("Chunk records do not end the record" + At(pos));
    ChunkIndex expect;
    expect.chunk_start_offset = pos;
    expect.chunk_length = rec.size();
    expect.compression = c.compression;
    expect.compressed_size = c.records.size();
    expect.uncompressed_size = c.uncompressed_size;
    std::map<uint16_t, std::set<std::pair<uint64_t, uint64_t>>> messages;  // channel -> (time, offset)
    if (!c.compression.empty()) {
      Error("Chunk compression " + util::QuotePrefix(c.compression) + " not supported by this validator" + At(pos));
    } else {
      if (c.uncompressed_size != c.records.size()) Error("Chunk uncompressed_size mismatch" + At(pos));
      if (c.uncompressed_crc != 0 && c.uncompressed_crc != Crc32(c.records)) Error("Chunk CRC mismatch" + At(pos));
      bool any = false;
      uint64_t t0 = 0;
      uint64_t t1 = 0;
      for (uint64_t off = 0; off < c.records.size();) {
        auto inner = RecordAt(c.records, off);
        if (!inner) {
          Error("incomplete record inside the chunk" + At(records_at + off));
          break;
        }
        if (inner->opcode == Opcode::kSchema) {
          Define(ParseSchema(inner->content), records_at + off);
        } else if (inner->opcode == Opcode::kChannel) {
          Define(ParseChannel(inner->content), records_at + off);
        } else if (inner->opcode == Opcode::kMessage) {
          MessageView m = ParseMessage(inner->content);
          CountMessage(m, records_at + off);
          messages[m.channel_id].insert({m.log_time_ns, off});
          t0 = any ? std::min(t0, m.log_time_ns) : m.log_time_ns;
          t1 = any ? std::max(t1, m.log_time_ns) : m.log_time_ns;
          any = true;
        } else {
          Error("record with opcode " + std::to_string(static_cast<int>(inner->opcode)) + " inside a chunk" +
                At(records_at + off));
        }
        off += inner->size();
      }
      if (c.message_start_time_ns != t0 || c.message_end_time_ns != t1) {
        Error("Chunk message time range does not match its messages" + At(pos));
      }
    }
    expect.message_start_time_ns = c.message_start_time_ns;
    expect.message_end_time_ns = c.message_end_time_ns;

    uint64_t next = pos + rec.size();
    const uint64_t indexes_at = next;
    std::map<uint16_t, std::set<std::pair<uint64_t, uint64_t>>> indexed;
    while (next < footer_at_) {
      auto idx = RecordAt(b_.subspan(0, footer_at_), next);
      if (!idx || idx->opcode != Opcode::kMessageIndex) break;
      MessageIndexRecord mi = ParseMessageIndex(idx->content);
      if (expect.message_index_offsets.count(mi.channel_id) != 0) {
        Error("two Message Indexes for channel " + std::to_string(mi.channel_id) + At(next));
      }
      expect.message_index_offsets[mi.channel_id] = next;
      for (const auto& e : mi.entries) indexed[mi.channel_id].insert(e);
      if (mi.entries.size() != indexed[mi.channel_id].size()) Error("duplicate Message Index entries" + At(next));
      next += idx->size();
    }
    expect.message_index_length = next - indexes_at;
    if (c.compression.empty() && !expect.message_index_offsets.empty() && indexed != messages) {
      Error("Message Indexes after the chunk do not match its messages" + At(pos));
    }
    chunks_.push_back(expect);
    return next;
  }

  void CheckSummary() {
    if (data_end_after_ == 0 || !has_footer_) return;
    if (footer_.summary_start == 0) {
      if (data_end_after_ != footer_at_) Error("records between Data End and Footer but summary_start is 0");
      return;
    }
    r_.has_summary = true;
    if (footer_.summary_start != data_end_after_) Error("Footer summary_start is not just after Data End");
    const uint64_t summary_end = footer_.summary_offset_start != 0 ? footer_.summary_offset_start : footer_at_;
    if (summary_end < footer_.summary_start || summary_end > footer_at_) {
      Error("Footer summary_offset_start out of range");
      return;
    }
    if (footer_.summary_crc != 0 &&
        footer_.summary_crc != Crc32(b_.subspan(footer_.summary_start, footer_at_ + 1 + 8 + 16 - footer_.summary_start))) {
      Error("Footer summary CRC mismatch");
    }
    std::map<uint16_t, Schema> schemas;
    std::map<uint16_t, Channel> channels;
    std::vector<ChunkIndex> chunk_indexes;
    std::optional<Statistics> stats;
    std::map<Opcode, std::pair<uint64_t, uint64_t>> groups;  // opcode -> [start, end)
    std::optional<Opcode> last;
    auto bounded = b_.subspan(0, summary_end);
    for (uint64_t pos = data_end_after_; pos < summary_end;) {
      auto rec = RecordAt(bounded, pos);
      if (!rec) {
        Error("incomplete record in the summary" + At(pos));
        return;
      }
      if (!last || *last != rec->opcode) {
        if (groups.count(rec->opcode) != 0) Error("summary records not grouped by opcode" + At(pos));
        groups[rec->opcode] = {pos, pos};
        last = rec->opcode;
      }
      groups[rec->opcode].second = pos + rec->size();
      switch (rec->opcode) {
        case Opcode::kSchema: {
          Schema s = ParseSchema(rec->content);
          schemas[s.id] = s;
          break;
        }
        case Opcode::kChannel: {
          Channel ch = ParseChannel(rec->content);
          channels[ch.id] = ch;
          break;
        }
        case Opcode::kChunkIndex:
          chunk_indexes.push_back(ParseChunkIndex(rec->content));
          break;
        case Opcode::kStatistics:
          if (stats) Error("more than one Statistics record");
          stats = ParseStatistics(rec->content);
          break;
        case Opcode::kAttachmentIndex:
        case Opcode::kMetadataIndex:
          break;
        default:
          Error("record with opcode " + std::to_string(static_cast<int>(rec->opcode)) +
                " not allowed in the summary" + At(pos));
      }
      pos += rec->size();
    }
    if (schemas != schemas_) Error("summary Schemas differ from the data section's");
    if (channels != channels_) Error("summary Channels differ from the data section's");
    if (!chunk_indexes.empty() || !chunks_.empty()) {
      if (chunk_indexes.size() != chunks_.size()) {
        Error("summary has " + std::to_string(chunk_indexes.size()) + " Chunk Indexes for " +
              std::to_string(chunks_.size()) + " chunks");
      } else {
        for (size_t i = 0; i < chunks_.size(); ++i) {
          if (!(chunk_indexes[i] == chunks_[i])) Error("Chunk Index " + std::to_string(i) + " does not match its chunk");
        }
      }
    }
    if (stats) {
      Statistics want;
      want.message_count = r_.message_count;
      want.schema_count = static_cast<uint16_t>(schemas_.size());
      want.channel_count = static_cast<uint32_t>(channels_.size());
      want.attachment_count = stats->attachment_count;
      want.metadata_count = stats->metadata_count;
      want.chunk_count = static_cast<uint32_t>(chunks_.size());
      want.message_start_time_ns = r_.message_start_time_ns;
      want.message_end_time_ns = r_.message_end_time_ns;
      want.channel_message_counts = stats->channel_message_counts.empty() ? stats->channel_message_counts
                                                                           : r_.channel_message_counts;
      if (!(want == *stats)) Error("Statistics do not match the data section");
    }
    // Summary Offsets.
    for (uint64_t pos = summary_end; pos < footer_at_;) {
      auto rec = RecordAt(b_.subspan(0, footer_at_), pos);
      if (!rec || rec->opcode != Opcode::kSummaryOffset) {
        Error("non Summary Offset record in the summary offset section" + At(pos));
        return;
      }
      SummaryOffsetRecord so = ParseSummaryOffset(rec->content);
      auto g = groups.find(so.group_opcode);
      if (g == groups.end() || g->second.first != so.group_start ||
          g->second.second - g->second.first != so.group_length) {
        Error("Summary Offset for opcode " + std::to_string(static_cast<int>(so.group_opcode)) +
              " does not match its group" + At(pos));
      }
      pos += rec->size();
    }
  }

  std::span<const uint8_t> b_;
  ValidationReport r_;
  uint64_t data_begin_ = 0;
  uint64_t footer_at_ = 0;
  uint64_t data_end_after_ = 0;
  bool has_footer_ = false;
  FooterRecord footer_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<ChunkIndex> chunks_;
};

}  // namespace

ValidationReport Validate(const std::string& path) {
  MappedFile file(path);
  return Validator(file.bytes()).Run();
}

}  // namespace rockex::recording
