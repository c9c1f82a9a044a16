// The recorder's file side without DDS: samples of one rig's topics (their
// CDR bytes as DDS carried them) in, MCAP files out (ARCHITECTURE.md "Files
// on disk"), split per episode or by size/time.
//
// MCAP layout: one Schema per type (encoding "omgidl", name
// "rockex::<Type>", data = the IDL text of the idl/*.idl file defining it),
// one Channel per DDS topic (topic "/<rig>/<dds topic>", message encoding
// "cdr", metadata partition, type, dds_topic), one Message per sample
// (derived channels, the scene, carry their own encodings: TopicSpec):
// data = CDR with its 4-byte encapsulation header, log_time = receive time
// (ns since the Unix epoch), publish_time = the writer's source timestamp
// (ns; clamped at 0), sequence = 1, 2, ... per channel over the whole
// recording (continuing across files, so a gap means a lost message).
//
// Rotation (RotationDecision below): an EpisodeEvent BEGIN that begins an
// episode (rig/episode_tracker.h: not a repeat, not a BEGIN whose END came
// first) opens a new file (per-episode mode) named RecordingFileName(dir, rig, open time, episode,
// part); part counts size/time rotations inside one episode; an
// EpisodeEvent END flushes the file (closes its chunk: recoverable to there
// without salvaging) in every mode. The BEGIN message is the first message
// of its file. Size/time limits (RotationLimits) apply in the per-episode
// and size modes; mode none writes one file. A name that already exists
// gets the next free part number (never overwritten).
//
// Not thread-safe: the recorder's writer thread owns it.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "recording/rotating_writer.h"
#include "rig/episode_tracker.h"
#include "rig/messages.h"
#include "rig_schema/rig_schema.h"

namespace rockex::recorder {

enum class RotateMode { kPerEpisode, kSize, kNone };
// "per-episode" | "size" | "none"; throws std::invalid_argument otherwise.
RotateMode ParseRotateMode(const std::string& text);
const char* ToString(RotateMode mode);

// What to do with the file around one EpisodeEvent sample.
struct RotationAction {
  bool rotate_before = false;  // close the open file first; the event opens the next one
  bool flush_after = false;    // flush once the event is written
};
// `change`: what the event did to the recorder's EpisodeTracker;
// `file_episode`: the episode the open file was named for (nullopt: no file
// open); `file_ended`: that file has seen its episode's END. Only a BEGIN
// that began an episode rotates (a repeat from a second publisher or from
// transient-local history, or a BEGIN whose END came first, does not), and
// not when the open file was opened for that episode before its BEGIN came
// (a file named for episode 0 at start-up, before rig_sim's BEGIN 0). Every
// END flushes.
RotationAction RotationDecision(RotateMode mode, const rig::EpisodeEvent& event, rig::EpisodeChange change,
                                std::optional<uint32_t> file_episode, bool file_ended);

// One recorded topic (the rig's schema source, shared with the live view).
using rig_schema::TopicSpec;

struct RecordedSample {
  uint32_t topic_index = 0;          // into the TopicSpec list
  std::vector<uint8_t> cdr;          // encapsulation header + payload
  int64_t source_timestamp_ns = 0;
  int64_t receive_time_ns = 0;       // since the Unix epoch
  std::optional<rig::EpisodeEvent> episode;  // set for EpisodeEvent samples that decoded
};

// Puts the samples taken from every reader in one drain round into source
// time order (stable: equal stamps keep their take order). The recorder
// takes its readers one after another, so a RockPose written just after an
// EpisodeEvent BEGIN can be taken before it; recorded in take order it
// would land in the previous episode's file. The recorder takes the
// EpisodeEvent reader first and again last in each round, so a BEGIN that
// reached it before such a pose is in the same round, and this sort puts
// the BEGIN first. A topic's own samples keep their order when its writer's
// stamps increase (one writer per rig and topic).
void OrderRound(std::vector<RecordedSample>& round);

// One drain round of the recorder's readers, in the order OrderRound needs:
// clears `round`, then take(i, round) for the EpisodeEvent reader
// (`episode_reader`; nullopt: none), every other reader in index order and
// the EpisodeEvent reader again, then OrderRound. take appends the samples
// reader i holds now and returns whether it had any; DrainRound returns
// whether any take had (the caller repeats rounds until one has none).
bool DrainRound(std::size_t readers, std::optional<std::size_t> episode_reader,
                const std::function<bool(std::size_t, std::vector<RecordedSample>&)>& take,
                std::vector<RecordedSample>& round);

struct RecorderConfig {
  std::string out_dir;       // must exist
  std::string rig;           // [A-Za-z0-9_.-]+
  RotateMode mode = RotateMode::kPerEpisode;
  recording::RotationLimits limits;
  recording::McapWriterOptions writer;  // write_through stays on: crash safety
  // Wall clock for file names; tests inject one.
  std::function<std::chrono::system_clock::time_point()> clock = [] { return std::chrono::system_clock::now(); };
};

struct RecorderStats {
  uint64_t messages = 0;
  uint64_t bytes = 0;                  // message payload bytes
  std::vector<uint64_t> per_topic;     // messages per TopicSpec
  uint64_t episodes_begun = 0;          // BEGINs that began an episode
  uint64_t episodes_ended = 0;          // END samples
  rig::EpisodeCounts episode_events;    // the tracker's counts (repeats, late BEGINs, ...)
};

class RecorderCore {
 public:
  // Registers a schema per type and a channel per topic. Throws
  // std::invalid_argument for an empty topic list, an empty/unknown-IDL
  // topic, or a bad rig id (see RecordingFileName).
  RecorderCore(RecorderConfig config, std::vector<TopicSpec> topics);
  ~RecorderCore();

  // Writes one sample (rotating/flushing around EpisodeEvents). Throws
  // std::invalid_argument for an unknown topic index, recording::McapError
  // on I/O failure.
  void Record(const RecordedSample& sample);
  // Flush of the open file (see McapWriter::Flush).
  void Flush();
  // Closes the open file (complete, with summary). Idempotent.
  void Close();

  const RecorderStats& stats() const { return stats_; }
  // Every file begun so far (closed ones and the open one), in order.
  std::vector<std::string> files() const;
  std::optional<std::string> current_path() const { return writer_->current_path(); }
  // The channel topic of a TopicSpec: "/<rig>/<dds topic>".
  static std::string ChannelTopic(const std::string& rig, const std::string& dds_topic);

 private:
  std::string PathFor(uint32_t file_index);

  RecorderConfig config_;
  std::vector<TopicSpec> topics_;
  std::vector<uint16_t> channel_ids_;
  std::vector<uint32_t> sequences_;
  std::unique_ptr<recording::RotatingMcapWriter> writer_;
  RecorderStats stats_;
  rig::EpisodeTracker episodes_;
  uint32_t episode_ = 0;                  // what the next file is named for
  std::optional<uint32_t> file_episode_;  // the open file's
  bool file_ended_ = false;
  std::optional<uint32_t> named_episode_; // last file name's episode and part
  uint32_t part_ = 0;
  std::vector<std::string> all_files_;
};

}  // namespace rockex::recorder
