#include "services/recorder/recorder_core.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "recording/recording_path.h"

namespace rockex::recorder {

RotateMode ParseRotateMode(const std::string& text) {
  if (text == "per-episode") return RotateMode::kPerEpisode;
  if (text == "size") return RotateMode::kSize;
  if (text == "none") return RotateMode::kNone;
  throw std::invalid_argument("rotate mode must be per-episode, size or none, not '" + text + "'");
}

const char* ToString(RotateMode mode) {
  switch (mode) {
    case RotateMode::kPerEpisode: return "per-episode";
    case RotateMode::kSize: return "size";
    case RotateMode::kNone: return "none";
  }
  return "?";
}

RotationAction RotationDecision(RotateMode mode, const rig::EpisodeEvent& event, rig::EpisodeChange change,
                                std::optional<uint32_t> file_episode, bool file_ended) {
  RotationAction a;
  if (!event.begin()) {
    a.flush_after = true;
    return a;
  }
  if (mode == RotateMode::kPerEpisode && file_episode.has_value() && change == rig::EpisodeChange::kBegun) {
    const bool opened_for_it = *file_episode == event.episode && !file_ended;
    a.rotate_before = !opened_for_it;
  }
  return a;
}

void OrderRound(std::vector<RecordedSample>& round) {
  std::stable_sort(round.begin(), round.end(), [](const RecordedSample& a, const RecordedSample& b) {
    return a.source_timestamp_ns < b.source_timestamp_ns;
  });
}

bool DrainRound(std::size_t readers, std::optional<std::size_t> episode_reader,
                const std::function<bool(std::size_t, std::vector<RecordedSample>&)>& take,
                std::vector<RecordedSample>& round) {
  round.clear();
  bool any = false;
  if (episode_reader) any |= take(*episode_reader, round);
  for (std::size_t i = 0; i < readers; ++i) {
    if (i != episode_reader) any |= take(i, round);
  }
  if (episode_reader) any |= take(*episode_reader, round);
  OrderRound(round);
  return any;
}

std::string RecorderCore::ChannelTopic(const std::string& rig, const std::string& dds_topic) {
  return rig_schema::ChannelTopic(rig, dds_topic);
}

RecorderCore::RecorderCore(RecorderConfig config, std::vector<TopicSpec> topics)
    : config_(std::move(config)), topics_(std::move(topics)) {
  if (topics_.empty()) throw std::invalid_argument("recorder: no topics to record");
  // Validates the rig id early (throws std::invalid_argument).
  (void)recording::RecordingFileName(config_.out_dir, config_.rig, config_.clock(), 0);
  recording::RotationLimits limits = config_.mode == RotateMode::kNone ? recording::RotationLimits{} : config_.limits;
  writer_ = std::make_unique<recording::RotatingMcapWriter>([this](uint32_t i) { return PathFor(i); }, limits,
                                                            config_.writer);
  for (const TopicSpec& t : topics_) {
    if (t.dds_topic.empty() || t.type_name.empty()) throw std::invalid_argument("recorder: topic without a name or type");
    if (t.idl_text.empty()) throw std::invalid_argument("recorder: no IDL text for " + t.type_name);
    recording::Schema s;
    s.name = t.type_name;
    s.encoding = t.schema_encoding;
    s.data = t.idl_text;
    const uint16_t schema_id = writer_->AddSchema(s);
    recording::Channel c;
    c.schema_id = schema_id;
    c.topic = ChannelTopic(config_.rig, t.dds_topic);
    c.message_encoding = t.message_encoding;
    c.metadata = {{"partition", t.partition}, {"type", t.type_name}, {"dds_topic", t.dds_topic}};
    channel_ids_.push_back(writer_->AddChannel(c));
  }
  sequences_.assign(topics_.size(), 0);
  stats_.per_topic.assign(topics_.size(), 0);
}

RecorderCore::~RecorderCore() {
  try {
    Close();
  } catch (...) {
  }
}

std::string RecorderCore::PathFor(uint32_t /*file_index*/) {
  if (named_episode_ == episode_) {
    ++part_;
  } else {
    part_ = 0;
    named_episode_ = episode_;
  }
  const auto now = config_.clock();
  std::string path = recording::RecordingFileName(config_.out_dir, config_.rig, now, episode_, part_);
  while (std::filesystem::exists(path)) {
    path = recording::RecordingFileName(config_.out_dir, config_.rig, now, episode_, ++part_);
  }
  file_episode_ = episode_;
  file_ended_ = false;
  all_files_.push_back(path);
  return path;
}

void RecorderCore::Record(const RecordedSample& sample) {
  if (sample.topic_index >= topics_.size()) throw std::invalid_argument("recorder: unknown topic index");
  RotationAction action;
  if (sample.episode) {
    const rig::EpisodeEvent& event = *sample.episode;
    const rig::EpisodeChange change = episodes_.OnEvent(event);
    stats_.episode_events = episodes_.counts();
    const bool open = writer_->current_path().has_value();
    action = RotationDecision(config_.mode, event, change, open ? file_episode_ : std::nullopt, file_ended_);
    if (change == rig::EpisodeChange::kBegun) {
      episode_ = event.episode;
      ++stats_.episodes_begun;
    }
    if (action.rotate_before) writer_->Rotate();
  }
  const uint32_t seq = ++sequences_[sample.topic_index];
  writer_->Write(channel_ids_[sample.topic_index], seq, static_cast<uint64_t>(std::max<int64_t>(0, sample.receive_time_ns)),
                 static_cast<uint64_t>(std::max<int64_t>(0, sample.source_timestamp_ns)), sample.cdr);
  ++stats_.messages;
  stats_.bytes += sample.cdr.size();
  ++stats_.per_topic[sample.topic_index];
  if (sample.episode && !sample.episode->begin()) {
    file_ended_ = true;
    ++stats_.episodes_ended;
  }
  if (action.flush_after) writer_->Flush();
}

void RecorderCore::Flush() { writer_->Flush(); }

void RecorderCore::Close() {
  if (writer_) writer_->Close();
}

std::vector<std::string> RecorderCore::files() const { return all_files_; }

}  // namespace rockex::recorder
