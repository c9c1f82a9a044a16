// Offline estimation over an MCAP recording.
#include "estimator/offline.h"

#include <map>
#include <stdexcept>
#include <string_view>

#include "dds/rig_convert.h"
#include "dds/raw.h"
#include "dds/types.h"
#include "recording/mcap_reader.h"

namespace rockex::estimator {
namespace {

bool TopicIs(std::string_view topic, std::string_view name) {
  if (topic == name) return true;
  return topic.size() > name.size() && topic.substr(topic.size() - name.size()) == name &&
         topic[topic.size() - name.size() - 1] == '/';
}

enum class Kind { kPose, kBucket, kCommand, kEpisode };

// Decodes into `out`; false (counted as undecodable) when the bytes are not a T.
template <class T>
bool Decode(std::span<const uint8_t> bytes, dds::Owned<T>& out) {
  return dds::DecodeCdr(bytes, out, nullptr);
}

}  // namespace

OfflineStats EstimateRecording(const std::string& mcap_path, EstimatorCore& core,
                               const std::function<void(const rig::RockEstimate&)>& on_estimate) {
  recording::McapReader reader(mcap_path);
  std::map<uint16_t, Kind> kinds;
  for (const auto& [id, ch] : reader.channels()) {
    std::optional<Kind> k;
    if (TopicIs(ch.topic, "RockPose")) k = Kind::kPose;
    if (TopicIs(ch.topic, "BucketState")) k = Kind::kBucket;
    if (TopicIs(ch.topic, "BucketCommand")) k = Kind::kCommand;
    if (TopicIs(ch.topic, "EpisodeEvent")) k = Kind::kEpisode;
    if (!k) continue;
    if (ch.message_encoding != "cdr") {
      throw std::runtime_error("channel " + ch.topic + " is '" + ch.message_encoding + "', not cdr");
    }
    kinds[id] = *k;
  }
  OfflineStats stats;
  auto drain = [&] {
    for (const rig::RockEstimate& e : core.TakeEstimates()) {
      ++stats.estimates;
      stats.stale += e.stale ? 1 : 0;
      if (on_estimate) on_estimate(e);
    }
  };
  reader.ForEachMessage({}, [&](const recording::MessageView& m) {
    const auto it = kinds.find(m.channel_id);
    if (it == kinds.end()) return;
    const int64_t now = static_cast<int64_t>(m.log_time_ns);
    ++stats.messages;
    bool ok = true;
    std::string why;
    switch (it->second) {
      case Kind::kPose: {
        dds::Owned<rockex_RockPose> s;
        if ((ok = Decode(m.data, s))) core.OnRockPose(dds::FromDds(*s), now);
        break;
      }
      case Kind::kBucket: {
        dds::Owned<rockex_BucketState> s;
        if ((ok = Decode(m.data, s))) {
          const auto state = dds::FromDds(*s, why);
          if ((ok = state.has_value())) core.OnBucketState(*state, now);
        }
        break;
      }
      case Kind::kCommand: {
        dds::Owned<rockex_BucketCommand> s;
        if ((ok = Decode(m.data, s))) {
          const auto command = dds::FromDds(*s, why);
          if ((ok = command.has_value())) core.OnCommand(*command, now);
        }
        break;
      }
      case Kind::kEpisode: {
        dds::Owned<rockex_EpisodeEvent> s;
        if ((ok = Decode(m.data, s))) {
          const auto ev = dds::FromDds(*s, why);
          if ((ok = ev.has_value()) && core.OnEpisodeEvent(*ev, now) == rig::EpisodeChange::kBegun) {
            stats.episodes.push_back({ev->episode, ev->rock_id, ev->rock_length_m, ev->scenario});
          }
        }
        break;
      }
    }
    if (!ok) ++stats.undecodable;  // one bad sample does not end the run
    core.Poll(now);
    drain();
  });
  core.Flush();
  drain();
  return stats;
}

}  // namespace rockex::estimator
