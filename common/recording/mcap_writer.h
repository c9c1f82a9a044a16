// McapWriter: writes one MCAP file (https://mcap.dev/spec) so that it stays
// readable up to its last complete record when the process is killed.
//
// Layout: magic, Header, then uncompressed Chunks, each followed by one
// Message Index per channel in it; Schema/Channel records go into the open
// chunk (or the data section when none is open); Close() adds Data End and a
// full summary (Schemas, Channels, Chunk Indexes, Statistics, Summary
// Offsets), Footer and magic, with every CRC filled in.
//
// Crash safety: each message reaches the OS (write(2)) before Write()
// returns when `write_through` is set (the default), so SIGKILL loses
// nothing already written. A chunk is written as it fills: its header goes
// out first with placeholder lengths and is patched in place (one pwrite of
// the 49 header bytes) when the chunk closes. A killed writer therefore
// leaves a file whose last chunk has length 0xFFFF'FFFF'FFFF'FFFF and no
// summary; Recover() (mcap_recover.h) turns it into a complete file.
// Power loss is not covered unless the caller calls Sync().
//
// Not thread-safe: one thread owns a writer.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "recording/mcap_types.h"

namespace rockex::recording {

struct McapWriterOptions {
  std::string profile;                      // "" : no well-known profile
  std::string library;                      // "" : "rockex <version>"
  uint64_t chunk_size_bytes = 1u << 20;     // close a chunk when its records reach this, > 0
  uint64_t chunk_duration_ns = 1'000'000'000;  // ... or when its log-time span reaches this, > 0
  bool write_through = true;                // every Write() ends in write(2)
  size_t buffer_bytes = 64u << 10;          // write_through == false: flush at this many bytes
  bool sync_on_close = false;               // fdatasync before closing the file
};

// The placeholder a writer leaves in the length fields of the chunk it is
// filling (the record length and the records length).
inline constexpr uint64_t kOpenChunkLength = ~uint64_t{0};

class McapWriter {
 public:
  // Creates or truncates `path` and writes magic and Header.
  // Throws std::invalid_argument on zero chunk limits, McapError on I/O failure.
  explicit McapWriter(const std::string& path, McapWriterOptions options = {});
  // Close()s the file if still open; swallows errors (call Close() to see them).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  // Registers a schema and writes its record. `schema.id == 0` assigns the
  // next free id. Re-adding an identical schema returns its id; a different
  // schema under a used id throws std::invalid_argument, as does an empty name.
  uint16_t AddSchema(Schema schema);
  // Registers a channel and writes its record; same id rules as AddSchema.
  // Throws std::invalid_argument when schema_id is neither 0 nor registered,
  // or the topic is empty.
  uint16_t AddChannel(Channel channel);

  // Writes one Message record (data as it came off the wire, e.g. CDR with
  // its 4-byte encapsulation header). Throws std::invalid_argument on an
  // unregistered channel, McapError on I/O failure (the writer is then
  // unusable) or use after Close().
  void Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
             std::span<const uint8_t> data);

  // Closes the open chunk (writing its Message Indexes) and hands every
  // buffered byte to the OS: the file is then recoverable to this point
  // without salvaging. Call at episode end.
  void Flush();
  // Flush() then fdatasync(2): survives power loss too.
  void Sync();
  // Writes Data End, summary, Footer and magic and closes the file.
  // Idempotent. Throws McapError on I/O failure.
  void Close();

  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  // Bytes in the file so far (buffered ones included).
  uint64_t size_bytes() const { return file_pos_; }
  uint64_t message_count() const { return stats_.message_count; }
  // Statistics over everything written so far.
  Statistics statistics() const;
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }

 private:
  void CheckOpen() const;
  void Emit(const std::vector<uint8_t>& bytes, bool in_chunk);
  void FlushBuffer();
  void WriteAll(const uint8_t* p, size_t n);
  void Patch(uint64_t offset, const uint8_t* p, size_t n);
  void OpenChunk();
  void CloseChunk();
  void Fail();

  std::string path_;
  McapWriterOptions options_;
  int fd_ = -1;
  uint64_t file_pos_ = 0;       // logical end of file
  std::vector<uint8_t> buf_;    // bytes at [file_pos_ - buf_.size(), file_pos_) not yet written
  std::vector<uint8_t> scratch_;
  uint32_t data_crc_ = 0;       // of every byte before the open chunk (or all, when none is open)

  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  Statistics stats_;
  std::vector<ChunkIndex> chunk_indexes_;

  // The open chunk.
  bool chunk_open_ = false;
  uint64_t chunk_start_ = 0;       // file offset of its opcode
  uint64_t chunk_records_len_ = 0;
  uint32_t chunk_crc_ = 0;
  uint64_t chunk_start_time_ns_ = 0;
  uint64_t chunk_end_time_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_message_index_;
};

}  // namespace rockex::recording
