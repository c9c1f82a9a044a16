// RotatingMcapWriter: re-registers schemas and channels in each new file.
#include "recording/rotating_writer.h"

#include <stdexcept>

namespace rockex::recording {

RotatingMcapWriter::RotatingMcapWriter(std::function<std::string(uint32_t)> path_for, RotationLimits limits,
                                       McapWriterOptions options)
    : path_for_(std::move(path_for)), limits_(limits), options_(std::move(options)) {
  if (!path_for_) throw std::invalid_argument("RotatingMcapWriter: empty path function");
}

uint16_t RotatingMcapWriter::AddSchema(Schema schema) {
  if (schema.name.empty()) throw std::invalid_argument("RotatingMcapWriter::AddSchema: empty schema name");
  if (schema.id == 0) {
    for (const auto& [id, s] : schemas_) {
      if (s.name == schema.name && s.encoding == schema.encoding && s.data == schema.data) return id;
    }
    uint16_t id = 1;
    while (schemas_.count(id) != 0) ++id;
    schema.id = id;
  } else if (auto it = schemas_.find(schema.id); it != schemas_.end()) {
    if (it->second == schema) return schema.id;
    throw std::invalid_argument("RotatingMcapWriter::AddSchema: schema id " + std::to_string(schema.id) + " used");
  }
  if (writer_) writer_->AddSchema(schema);
  schemas_.emplace(schema.id, schema);
  return schema.id;
}

uint16_t RotatingMcapWriter::AddChannel(Channel channel) {
  if (channel.topic.empty()) throw std::invalid_argument("RotatingMcapWriter::AddChannel: empty topic");
  if (channel.schema_id != 0 && schemas_.count(channel.schema_id) == 0) {
    throw std::invalid_argument("RotatingMcapWriter::AddChannel: unknown schema id " + std::to_string(channel.schema_id));
  }
  if (channel.id == 0) {
    uint16_t id = 1;
    while (channels_.count(id) != 0) ++id;
    channel.id = id;
  } else if (auto it = channels_.find(channel.id); it != channels_.end()) {
    if (it->second == channel) return channel.id;
    throw std::invalid_argument("RotatingMcapWriter::AddChannel: channel id " + std::to_string(channel.id) + " used");
  }
  if (writer_) writer_->AddChannel(channel);
  channels_.emplace(channel.id, channel);
  return channel.id;
}

void RotatingMcapWriter::Open() {
  auto w = std::make_unique<McapWriter>(path_for_(next_index_), options_);
  ++next_index_;
  for (const auto& [id, s] : schemas_) w->AddSchema(s);
  for (const auto& [id, c] : channels_) w->AddChannel(c);
  writer_ = std::move(w);
  file_has_messages_ = false;
}

void RotatingMcapWriter::Write(uint16_t channel_id, uint32_t sequence, uint64_t log_time_ns,
                               uint64_t publish_time_ns, std::span<const uint8_t> data) {
  if (channels_.count(channel_id) == 0) {
    throw std::invalid_argument("RotatingMcapWriter::Write: unknown channel id " + std::to_string(channel_id));
  }
  if (writer_ && file_has_messages_) {
    const bool too_big = limits_.max_file_bytes != 0 && writer_->size_bytes() >= limits_.max_file_bytes;
    const bool too_long = limits_.max_file_duration_ns != 0 && log_time_ns >= file_first_log_time_ns_ &&
                          log_time_ns - file_first_log_time_ns_ >= limits_.max_file_duration_ns;
    if (too_big || too_long) Rotate();
  }
  if (!writer_) Open();
  writer_->Write(channel_id, sequence, log_time_ns, publish_time_ns, data);
  if (!file_has_messages_) {
    file_first_log_time_ns_ = log_time_ns;
    file_has_messages_ = true;
  }
}

void RotatingMcapWriter::Rotate() {
  if (!writer_) return;
  auto w = std::move(writer_);
  w->Close();
  finished_.push_back(w->path());
}

void RotatingMcapWriter::Flush() {
  if (writer_) writer_->Flush();
}

void RotatingMcapWriter::Close() { Rotate(); }

std::optional<std::string> RotatingMcapWriter::current_path() const {
  if (!writer_) return std::nullopt;
  return writer_->path();
}

}  // namespace rockex::recording
