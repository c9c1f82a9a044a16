// MCAP record types as rockex uses them (https://mcap.dev/spec, major
// version 0): the values a writer registers and a reader hands back.
// Timestamps are uint64 nanoseconds since an epoch the recorder chooses (the
// rig clock, see idl/rig.idl).
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockex::recording {

// A file that is not MCAP, is malformed where it must not be, or an I/O
// failure (the message carries the path and errno text).
class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Record opcodes of the specification.
enum class Opcode : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// The 8 magic bytes at both ends of a file.
inline constexpr uint8_t kMcapMagic[8] = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

struct Schema {
  uint16_t id = 0;          // 0 asks the writer to assign one; never 0 in a file
  std::string name;         // e.g. "rockex::RockPose"
  std::string encoding;     // e.g. "omgidl"
  std::string data;         // e.g. the IDL text defining `name`
  bool operator==(const Schema&) const = default;
};

struct Channel {
  uint16_t id = 0;          // 0 asks the writer to assign one
  uint16_t schema_id = 0;   // 0: no schema
  std::string topic;        // e.g. "RockPose"
  std::string message_encoding;  // e.g. "cdr"
  std::map<std::string, std::string> metadata;
  bool operator==(const Channel&) const = default;
};

// One message as a reader returns it. `data` points into the reader's
// mapping of the file and is valid while the reader lives.
struct MessageView {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  std::span<const uint8_t> data;
  // Where the Message record (opcode byte) starts in the file and its total
  // size including opcode and length prefix; only meaningful for messages in
  // the data section or in uncompressed chunks (always the case for rockex files).
  uint64_t file_offset = 0;
  uint64_t record_size = 0;
};

// An owning copy of a message.
struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0;
  uint64_t publish_time_ns = 0;
  std::vector<uint8_t> data;
  bool operator==(const Message&) const = default;
};

struct Statistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0;
  uint32_t attachment_count = 0;
  uint32_t metadata_count = 0;
  uint32_t chunk_count = 0;
  uint64_t message_start_time_ns = 0;  // 0 when there are no messages
  uint64_t message_end_time_ns = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
  bool operator==(const Statistics&) const = default;
};

struct ChunkIndex {
  uint64_t message_start_time_ns = 0;
  uint64_t message_end_time_ns = 0;
  uint64_t chunk_start_offset = 0;
  uint64_t chunk_length = 0;  // whole record, opcode and length prefix included
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0;
  uint64_t uncompressed_size = 0;
  bool operator==(const ChunkIndex&) const = default;
};

}  // namespace rockex::recording
