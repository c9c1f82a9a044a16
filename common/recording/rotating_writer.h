// RotatingMcapWriter: a recording split over several MCAP files (one per
// episode, or per size/time limit inside one), each complete on its own:
// every file gets every schema and channel, with the same ids in all files.
// Not thread-safe: one writer thread owns it (the recorder's).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "recording/mcap_writer.h"

namespace rockex::recording {

struct RotationLimits {
  uint64_t max_file_bytes = 0;        // 0: no size limit; else rotate once a file holds this much
                                      // (closing indexes and summary add ~16 B per message of its last chunk + ~1 kB)
  uint64_t max_file_duration_ns = 0;  // 0: no time limit; else rotate when log time moves this far past the file's first message
};

class RotatingMcapWriter {
 public:
  // `path_for(i)` names the i-th file (0, 1, ...); see RecordingFileName.
  // Throws std::invalid_argument when path_for is empty.
  RotatingMcapWriter(std::function<std::string(uint32_t file_index)> path_for, RotationLimits limits,
                     McapWriterOptions options = {});

  // Registers for this and every later file; ids as McapWriter::AddSchema/AddChannel.
  uint16_t AddSchema(Schema schema);
  uint16_t AddChannel(Channel channel);

  // Opens the next file when none is open, after rotating if a limit was
  // reached. Throws as McapWriter::Write.
  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::span<const uint8_t> data);
  // Closes the current file (complete, with summary); the next Write opens
  // the next one. No-op when none is open. Call on an episode boundary.
  void Rotate();
  void Flush();   // McapWriter::Flush on the open file
  void Close();   // Rotate(); nothing more is written

  // The open file's path, or nullopt.
  std::optional<std::string> current_path() const;
  // Files closed so far, in order.
  const std::vector<std::string>& finished_files() const { return finished_; }
  uint32_t next_file_index() const { return next_index_; }

 private:
  void Open();

  std::function<std::string(uint32_t)> path_for_;
  RotationLimits limits_;
  McapWriterOptions options_;
  std::unique_ptr<McapWriter> writer_;
  uint64_t file_first_log_time_ns_ = 0;
  bool file_has_messages_ = false;
  uint32_t next_index_ = 0;
  std::vector<std::string> finished_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
};

}  // namespace rockex::recording
