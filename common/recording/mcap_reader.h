// McapReader: messages of an MCAP file in log-time order, with its schemas
// and channels. Uses the summary (Chunk Indexes and Message Indexes) when the
// file has one, so a time window touches only the chunks that overlap it;
// otherwise scans the file front to back (also files cut short by a crash:
// everything up to the last complete record, see mcap_scan.h).
// Supports uncompressed chunks only (what McapWriter writes).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "recording/mapped_file.h"
#include "recording/mcap_encoding.h"
#include "recording/mcap_types.h"

namespace rockex::recording {

struct ReadOptions {
  uint64_t start_time_ns = 0;           // log_time >= start_time_ns
  uint64_t end_time_ns = UINT64_MAX;    // log_time <= end_time_ns
  std::vector<std::string> topics;      // empty: every topic
};

class McapReader {
 public:
  // Maps the file and reads its summary (or scans it). Throws McapError when
  // the file cannot be read, is not MCAP, or its summary is malformed.
  explicit McapReader(const std::string& path);

  const HeaderRecord& header() const { return header_; }
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  // True when messages are found through the summary's indexes.
  bool indexed() const { return indexed_; }
  // From the summary when present, else computed by the scan.
  const Statistics& statistics() const { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  // The channel with this topic, or nullptr.
  const Channel* FindChannel(std::string_view topic) const;
  // The schema of a channel, or nullptr when it has none.
  const Schema* SchemaOf(const Channel& channel) const;

  // Calls `fn` for each selected message in log-time order (ties in file
  // order). Views are valid while the reader lives. Throws McapError on a
  // malformed index or a compressed chunk.
  void ForEachMessage(const ReadOptions& options, const std::function<void(const MessageView&)>& fn) const;
  std::vector<Message> ReadMessages(const ReadOptions& options = {}) const;

 private:
  bool LoadSummary();
  void Scan();
  std::vector<MessageView> SelectIndexed(const ReadOptions& options,
                                         const std::vector<uint16_t>& channel_ids) const;

  MappedFile file_;
  HeaderRecord header_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  Statistics statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  bool indexed_ = false;
  std::vector<MessageView> scanned_;  // linear mode: every message, file order
};

}  // namespace rockex::recording
