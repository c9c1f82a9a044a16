// McapWriter: chunks written as they fill, header patched on close.
#include "recording/mcap_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "recording/crc32.h"
#include "recording/mcap_encoding.h"

#ifndef ROCKEX_RECORDING_VERSION
#define ROCKEX_RECORDING_VERSION "0"
#endif

namespace rockex::recording {
namespace {

constexpr uint64_t kChunkPatchBegin = 1;  // record length .. records length
constexpr uint64_t kChunkHeaderBytes = kRecordPrefixBytes + kChunkFixedBytes;  // 49

std::string ErrnoText(const std::string& what, const std::string& path) {
  return "mcap: " + what + " " + path + ": " + std::strerror(errno);
}

void PutU64(uint8_t* p, uint64_t v) { std::memcpy(p, &v, 8); }
void PutU32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); }

}  // namespace

McapWriter::McapWriter(const std::string& path, McapWriterOptions options)
    : path_(path), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0 || options_.chunk_duration_ns == 0) {
    throw std::invalid_argument("McapWriter: chunk_size_bytes and chunk_duration_ns must be > 0");
  }
  if (options_.library.empty()) options_.library = std::string("rockex ") + ROCKEX_RECORDING_VERSION;
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(ErrnoText("cannot create", path));
  buf_.reserve(options_.write_through ? 4096 : options_.buffer_bytes + 4096);
  scratch_.assign(std::begin(kMcapMagic), std::end(kMcapMagic));
  AppendHeader(scratch_, options_.profile, options_.library);
  Emit(scratch_, false);
  FlushBuffer();
}

McapWriter::~McapWriter() {
  try {
    Close();
  } catch (...) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
}

void McapWriter::CheckOpen() const {
  if (fd_ < 0) throw McapError("mcap: writer for " + path_ + " is closed or failed");
}

void McapWriter::Fail() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

void McapWriter::WriteAll(const uint8_t* p, size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      std::string msg = ErrnoText("write failed on", path_);
      Fail();
      throw McapError(msg);
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
}

void McapWriter::FlushBuffer() {
  if (buf_.empty()) return;
  WriteAll(buf_.data(), buf_.size());
  buf_.clear();
}

void McapWriter::Emit(const std::vector<uint8_t>& bytes, bool in_chunk) {
  if (in_chunk) {
    chunk_crc_ = Crc32Update(chunk_crc_, bytes.data(), bytes.size());
    chunk_records_len_ += bytes.size();
  } else {
    data_crc_ = Crc32Update(data_crc_, bytes.data(), bytes.size());
  }
  buf_.insert(buf_.end(), bytes.begin(), bytes.end());
  file_pos_ += bytes.size();
  if (options_.write_through || buf_.size() >= options_.buffer_bytes) FlushBuffer();
}

void McapWriter::Patch(uint64_t offset, const uint8_t* p, size_t n) {
  const uint64_t buffered_from = file_pos_ - buf_.size();
  if (offset < buffered_from) {
    size_t in_file = static_cast<size_t>(std::min<uint64_t>(n, buffered_from - offset));
    size_t done = 0;
    while (done < in_file) {
      ssize_t w = ::pwrite(fd_, p + done, in_file - done, static_cast<off_t>(offset + done));
      if (w < 0) {
        if (errno == EINTR) continue;
        std::string msg = ErrnoText("pwrite failed on", path_);
        Fail();
        throw McapError(msg);
      }
      done += static_cast<size_t>(w);
    }
    offset += in_file;
    p += in_file;
    n -= in_file;
  }
  if (n > 0) std::memcpy(buf_.data() + (offset - buffered_from), p, n);
}

uint16_t McapWriter::AddSchema(Schema schema) {
  CheckOpen();
  if (schema.name.empty()) throw std::invalid_argument("McapWriter::AddSchema: empty schema name");
  if (schema.id == 0) {
    for (const auto& [id, s] : schemas_) {
      if (s.name == schema.name && s.encoding == schema.encoding && s.data == schema.data) return id;
    }
    uint16_t id = 1;
    while (schemas_.count(id) != 0) {
      if (id == UINT16_MAX) throw std::invalid_argument("McapWriter::AddSchema: no free schema id");
      ++id;
    }
    schema.id = id;
  } else if (auto it = schemas_.find(schema.id); it != schemas_.end()) {
    if (it->second == schema) return schema.id;
    throw std::invalid_argument("McapWriter::AddSchema: schema id " + std::to_string(schema.id) + " already used");
  }
  scratch_.clear();
  AppendSchema(scratch_, schema);
  Emit(scratch_, chunk_open_);
  uint16_t id = schema.id;
  schemas_.emplace(id, std::move(schema));
  return id;
}

uint16_t McapWriter::AddChannel(Channel channel) {
  CheckOpen();
  if (channel.topic.empty()) throw std::invalid_argument("McapWriter::AddChannel: empty topic");
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0) {
    throw std::invalid_argument("McapWriter::AddChannel: unknown schema id " + std::to_string(channel.schema_id));
  }
  if (channel.id == 0) {
    uint16_t id = 1;
    while (channels_.count(id) != 0) {
      if (id == UINT16_MAX) throw std::invalid_argument("McapWriter::AddChannel: no free channel id");
      ++id;
    }
    channel.id = id;
  } else if (auto it = channels_.find(channel.id); it != channels_.end()) {
    if (it->second == channel) return channel.id;
    throw std::invalid_argument("McapWriter::AddChannel: channel id " + std::to_string(channel.id) +
                                " already used");
  }
  scratch_.clear();
  AppendChannel(scratch_, channel);
  Emit(scratch_, chunk_open_);
  uint16_t id = channel.id;
  stats_.channel_message_counts.emplace(id, 0);
  channels_.emplace(id, std::move(channel));
  return id;
}

void McapWriter::OpenChunk() {
  scratch_.clear();
  ByteWriter w(scratch_);
  w.U8(static_cast<uint8_t>(Opcode::kChunk));
  w.U64(kOpenChunkLength);
  w.U64(0);  // message_start_time
  w.U64(0);  // message_end_time
  w.U64(0);  // uncompressed_size
  w.U32(0);  // uncompressed_crc
  w.Str("");  // compression
  w.U64(kOpenChunkLength);  // records length
  chunk_start_ = file_pos_;
  // The header is not part of data_crc_ yet: it is added, final, on close.
  buf_.insert(buf_.end(), scratch_.begin(), scratch_.end());
  file_pos_ += scratch_.size();
  if (options_.write_through) FlushBuffer();
  chunk_open_ = true;
  chunk_records_len_ = 0;
  chunk_crc_ = 0;
  chunk_has_messages_ = false;
  chunk_start_time_ns_ = 0;
  chunk_end_time_ns_ = 0;
  chunk_message_index_.clear();
}

void McapWriter::CloseChunk() {
  if (!chunk_open_) return;
  uint8_t header[kChunkHeaderBytes];
  header[0] = static_cast<uint8_t>(Opcode::kChunk);
  PutU64(header + 1, kChunkFixedBytes + chunk_records_len_);
  PutU64(header + 9, chunk_start_time_ns_);
  PutU64(header + 17, chunk_end_time_ns_);
  PutU64(header + 25, chunk_records_len_);
  PutU32(header + 33, chunk_crc_);
  PutU32(header + 37, 0);
  PutU64(header + 41, chunk_records_len_);
  Patch(chunk_start_ + kChunkPatchBegin, header + kChunkPatchBegin, kChunkHeaderBytes - kChunkPatchBegin);
  data_crc_ = Crc32Update(data_crc_, header, kChunkHeaderBytes);
  data_crc_ = Crc32Combine(data_crc_, chunk_crc_, chunk_records_len_);
  chunk_open_ = false;

  ChunkIndex index;
  index.message_start_time_ns = chunk_start_time_ns_;
  index.message_end_time_ns = chunk_end_time_ns_;
  index.chunk_start_offset = chunk_start_;
  index.chunk_length = kChunkHeaderBytes + chunk_records_len_;
  index.compressed_size = chunk_records_len_;
  index.uncompressed_size = chunk_records_len_;
  const uint64_t indexes_start = file_pos_;
  scratch_.clear();
  for (auto& [channel_id, entries] : chunk_message_index_) {
    std::stable_sort(entries.begin(), entries.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    index.message_index_offsets[channel_id] = indexes_start + scratch_.size();
    AppendMessageIndex(scratch_, channel_id, entries);
  }
  index.message_index_length = scratch_.size();
  Emit(scratch_, false);
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
}

void McapWriter::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns, uint64_t publish_time_ns,
                       std::span<const uint8_t> data) {
  CheckOpen();
  auto counted = stats_.channel_message_counts.find(channel_id);
  if (counted == stats_.channel_message_counts.end()) {
    throw std::invalid_argument("McapWriter::Write: unknown channel id " + std::to_string(channel_id));
  }
  if (!chunk_open_) OpenChunk();
  const uint64_t offset_in_chunk = chunk_records_len_;
  scratch_.clear();
  AppendMessage(scratch_, channel_id, sequence, log_time_ns, publish_time_ns, data);
  Emit(scratch_, true);

  chunk_message_index_[channel_id].emplace_back(log_time_ns, offset_in_chunk);
  if (!chunk_has_messages_) {
    chunk_start_time_ns_ = chunk_end_time_ns_ = log_time_ns;
    chunk_has_messages_ = true;
  } else {
    chunk_start_time_ns_ = std::min(chunk_start_time_ns_, log_time_ns);
    chunk_end_time_ns_ = std::max(chunk_end_time_ns_, log_time_ns);
  }
  if (stats_.message_count == 0) {
    stats_.message_start_time_ns = stats_.message_end_time_ns = log_time_ns;
  } else {
    stats_.message_start_time_ns = std::min(stats_.message_start_time_ns, log_time_ns);
    stats_.message_end_time_ns = std::max(stats_.message_end_time_ns, log_time_ns);
  }
  ++stats_.message_count;
  ++counted->second;

  if (chunk_records_len_ >= options_.chunk_size_bytes ||
      chunk_end_time_ns_ - chunk_start_time_ns_ >= options_.chunk_duration_ns) {
    CloseChunk();
  }
}

void McapWriter::Flush() {
  CheckOpen();
  CloseChunk();
  FlushBuffer();
}

void McapWriter::Sync() {
  Flush();
  if (::fdatasync(fd_) != 0) {
    std::string msg = ErrnoText("fdatasync failed on", path_);
    Fail();
    throw McapError(msg);
  }
}

Statistics McapWriter::statistics() const {
  Statistics s = stats_;
  s.schema_count = static_cast<uint16_t>(schemas_.size());
  s.channel_count = static_cast<uint32_t>(channels_.size());
  s.chunk_count = static_cast<uint32_t>(chunk_indexes_.size() + (chunk_open_ ? 1 : 0));
  return s;
}

void McapWriter::Close() {
  if (fd_ < 0) return;
  CloseChunk();
  scratch_.clear();
  AppendDataEnd(scratch_, data_crc_);
  Emit(scratch_, false);

  const uint64_t summary_start = file_pos_;
  std::vector<uint8_t> summary;
  std::vector<std::pair<Opcode, std::pair<uint64_t, uint64_t>>> groups;
  auto group = [&](Opcode op, auto&& append_all) {
    size_t begin = summary.size();
    append_all();
    if (summary.size() > begin) groups.push_back({op, {summary_start + begin, summary.size() - begin}});
  };
  group(Opcode::kSchema, [&] {
    for (const auto& [id, s] : schemas_) AppendSchema(summary, s);
  });
  group(Opcode::kChannel, [&] {
    for (const auto& [id, c] : channels_) AppendChannel(summary, c);
  });
  group(Opcode::kChunkIndex, [&] {
    for (const auto& c : chunk_indexes_) AppendChunkIndex(summary, c);
  });
  group(Opcode::kStatistics, [&] { AppendStatistics(summary, statistics()); });
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, range] : groups) AppendSummaryOffset(summary, op, range.first, range.second);
  AppendFooter(summary, summary_start, summary_offset_start, 0);
  const uint32_t summary_crc = Crc32Update(0, summary.data(), summary.size() - 4);
  PutU32(summary.data() + summary.size() - 4, summary_crc);
  summary.insert(summary.end(), std::begin(kMcapMagic), std::end(kMcapMagic));
  Emit(summary, false);
  FlushBuffer();
  if (options_.sync_on_close && ::fdatasync(fd_) != 0) {
    std::string msg = ErrnoText("fdatasync failed on", path_);
    Fail();
    throw McapError(msg);
  }
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw McapError(ErrnoText("close failed on", path_));
}

}  // namespace rockex::recording
