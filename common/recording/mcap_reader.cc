// McapReader: summary first, linear scan as the fallback.
#include "recording/mcap_reader.h"

#include <algorithm>
#include <cstring>

#include "recording/mcap_scan.h"
#include "util/quote.h"

namespace rockex::recording {
namespace {

constexpr uint64_t kFooterRecordBytes = kRecordPrefixBytes + kFooterContentBytes;

bool Selected(const MessageView& m, const ReadOptions& o, const std::vector<uint16_t>& ids) {
  if (m.log_time_ns < o.start_time_ns || m.log_time_ns > o.end_time_ns) return false;
  return ids.empty() || std::find(ids.begin(), ids.end(), m.channel_id) != ids.end();
}

}  // namespace

McapReader::McapReader(const std::string& path) : file_(path) {
  auto bytes = file_.bytes();
  if (bytes.size() < sizeof kMcapMagic || std::memcmp(bytes.data(), kMcapMagic, sizeof kMcapMagic) != 0) {
    throw McapError("mcap: " + path + " is not an MCAP file");
  }
  auto header = RecordAt(bytes, sizeof kMcapMagic);
  if (!header || header->opcode != Opcode::kHeader) throw McapError("mcap: " + path + " has no Header");
  header_ = ParseHeader(header->content);
  if (!LoadSummary()) Scan();
}

bool McapReader::LoadSummary() {
  auto bytes = file_.bytes();
  if (bytes.size() < 2 * sizeof kMcapMagic + kFooterRecordBytes) return false;
  if (std::memcmp(bytes.data() + bytes.size() - sizeof kMcapMagic, kMcapMagic, sizeof kMcapMagic) != 0) return false;
  const uint64_t footer_at = bytes.size() - sizeof kMcapMagic - kFooterRecordBytes;
  auto footer_rec = RecordAt(bytes, footer_at);
  if (!footer_rec || footer_rec->opcode != Opcode::kFooter || footer_rec->content.size() != kFooterContentBytes) {
    return false;
  }
  FooterRecord footer = ParseFooter(footer_rec->content);
  if (footer.summary_start == 0) return false;
  if (footer.summary_start > footer_at) throw McapError("mcap: footer summary_start beyond the footer");
  const uint64_t summary_end = footer.summary_offset_start != 0 ? footer.summary_offset_start : footer_at;
  if (summary_end > footer_at || summary_end < footer.summary_start) {
    throw McapError("mcap: footer summary_offset_start out of range");
  }
  auto summary = bytes.subspan(0, summary_end);
  bool have_statistics = false;
  for (uint64_t pos = footer.summary_start; pos < summary_end;) {
    auto rec = RecordAt(summary, pos);
    if (!rec) throw McapError("mcap: truncated record in the summary section");
    switch (rec->opcode) {
      case Opcode::kSchema: {
        Schema s = ParseSchema(rec->content);
        schemas_[s.id] = s;
        break;
      }
      case Opcode::kChannel: {
        Channel c = ParseChannel(rec->content);
        channels_[c.id] = c;
        break;
      }
      case Opcode::kChunkIndex:
        chunk_indexes_.push_back(ParseChunkIndex(rec->content));
        break;
      case Opcode::kStatistics:
        statistics_ = ParseStatistics(rec->content);
        have_statistics = true;
        break;
      default:
        break;
    }
    pos += rec->size();
  }
  // Without chunk indexes (and with messages), the index cannot find them.
  if (chunk_indexes_.empty() && (!have_statistics || statistics_.message_count != 0)) {
    schemas_.clear();
    channels_.clear();
    statistics_ = {};
    return false;
  }
  indexed_ = true;
  return true;
}

void McapReader::Scan() {
  ScanVisitor v;
  v.on_schema = [&](const Schema& s) {
    if (s.id != 0) schemas_.emplace(s.id, s);
  };
  v.on_channel = [&](const Channel& c) { channels_.emplace(c.id, c); };
  v.on_message = [&](const MessageView& m) { scanned_.push_back(m); };
  ScanResult r = ScanMcap(file_.bytes(), v);
  statistics_ = {};
  statistics_.schema_count = static_cast<uint16_t>(schemas_.size());
  statistics_.channel_count = static_cast<uint32_t>(channels_.size());
  statistics_.chunk_count = static_cast<uint32_t>(r.chunks_complete + r.chunks_salvaged);
  for (const auto& [id, c] : channels_) statistics_.channel_message_counts[id] = 0;
  for (const auto& m : scanned_) {
    if (statistics_.message_count == 0) {
      statistics_.message_start_time_ns = statistics_.message_end_time_ns = m.log_time_ns;
    }
    statistics_.message_start_time_ns = std::min(statistics_.message_start_time_ns, m.log_time_ns);
    statistics_.message_end_time_ns = std::max(statistics_.message_end_time_ns, m.log_time_ns);
    ++statistics_.message_count;
    ++statistics_.channel_message_counts[m.channel_id];
  }
  std::stable_sort(scanned_.begin(), scanned_.end(),
                   [](const MessageView& a, const MessageView& b) { return a.log_time_ns < b.log_time_ns; });
}

const Channel* McapReader::FindChannel(std::string_view topic) const {
  for (const auto& [id, c] : channels_) {
    if (c.topic == topic) return &c;
  }
  return nullptr;
}

const Schema* McapReader::SchemaOf(const Channel& channel) const {
  auto it = schemas_.find(channel.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

std::vector<MessageView> McapReader::SelectIndexed(const ReadOptions& o,
                                                   const std::vector<uint16_t>& ids) const {
  auto bytes = file_.bytes();
  std::vector<MessageView> out;
  for (const ChunkIndex& ci : chunk_indexes_) {
    if (ci.message_end_time_ns < o.start_time_ns || ci.message_start_time_ns > o.end_time_ns) continue;
    if (ci.message_index_offsets.empty()) continue;
    if (!ci.compression.empty()) {
      throw McapError("mcap: compressed chunk (" + util::QuotePrefix(ci.compression) + ") not supported");
    }
    auto chunk_rec = RecordAt(bytes, ci.chunk_start_offset);
    if (!chunk_rec || chunk_rec->opcode != Opcode::kChunk) throw McapError("mcap: chunk index points at no chunk");
    ChunkRecord chunk = ParseChunk(chunk_rec->content);
    const uint64_t records_at = static_cast<uint64_t>(chunk.records.data() - bytes.data());
    for (const auto& [channel_id, index_at] : ci.message_index_offsets) {
      if (!ids.empty() && std::find(ids.begin(), ids.end(), channel_id) == ids.end()) continue;
      auto idx_rec = RecordAt(bytes, index_at);
      if (!idx_rec || idx_rec->opcode != Opcode::kMessageIndex) {
        throw McapError("mcap: message index offset points at no message index");
      }
      MessageIndexRecord idx = ParseMessageIndex(idx_rec->content);
      for (const auto& [log_time, offset] : idx.entries) {
        if (log_time < o.start_time_ns || log_time > o.end_time_ns) continue;
        auto rec = RecordAt(chunk.records, offset);
        if (!rec || rec->opcode != Opcode::kMessage) throw McapError("mcap: message index points at no message");
        MessageView m = ParseMessage(rec->content);
        m.file_offset = records_at + offset;
        m.record_size = rec->size();
        out.push_back(m);
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const MessageView& a, const MessageView& b) {
    return a.log_time_ns != b.log_time_ns ? a.log_time_ns < b.log_time_ns : a.file_offset < b.file_offset;
  });
  return out;
}

void McapReader::ForEachMessage(const ReadOptions& options,
                                const std::function<void(const MessageView&)>& fn) const {
  std::vector<uint16_t> ids;
  for (const auto& topic : options.topics) {
    for (const auto& [id, c] : channels_) {
      if (c.topic == topic) ids.push_back(id);
    }
  }
  if (!options.topics.empty() && ids.empty()) return;
  if (indexed_) {
    for (const MessageView& m : SelectIndexed(options, ids)) fn(m);
    return;
  }
  for (const MessageView& m : scanned_) {
    if (Selected(m, options, ids)) fn(m);
  }
}

std::vector<Message> McapReader::ReadMessages(const ReadOptions& options) const {
  std::vector<Message> out;
  ForEachMessage(options, [&](const MessageView& m) {
    out.push_back({m.channel_id, m.sequence, m.log_time_ns, m.publish_time_ns,
                   std::vector<uint8_t>(m.data.begin(), m.data.end())});
  });
  return out;
}

}  // namespace rockex::recording
