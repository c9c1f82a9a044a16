#include "services/foxglove_bridge/rig_feed.h"

#include <algorithm>

namespace rockex::foxglove {
namespace {

std::span<const uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

}  // namespace

RigFeed::RigFeed(BridgeCore& core, std::string rig, std::vector<rig_schema::TopicSpec> topics, RigFeedOptions options)
    : core_(core), rig_(std::move(rig)), topics_(std::move(topics)), options_(std::move(options)),
      scene_(rig_, scene::SceneStreamOptions{options_.min_scene_interval, options_.clock}) {
  for (const auto& t : topics_) {
    topic_channels_.push_back(core_.AddChannel(Channel{0, rig_schema::ChannelTopic(rig_, t.dds_topic),
                                                       t.message_encoding, t.type_name, t.idl_text,
                                                       t.schema_encoding}));
  }
  const auto scene_specs = scene::SceneTopicSpecs(rig_);
  std::vector<uint32_t> ids;
  for (const auto& t : scene_specs) {
    ids.push_back(core_.AddChannel(Channel{0, rig_schema::ChannelTopic(rig_, t.dds_topic), t.message_encoding,
                                           t.type_name, t.idl_text, t.schema_encoding}));
  }
  scene_channel_ = ids[0];
  tf_channel_ = ids[1];
}

void RigFeed::OnSample(std::size_t topic_index, std::span<const uint8_t> cdr) {
  const auto& topic = topics_.at(topic_index).dds_topic;
  const uint64_t malformed_before = scene_.scene().malformed();
  scene_out_.clear();
  const scene::RigScene::FeedResult r =
      scene_.Feed(topic, cdr, scene_out_, core_.HasSubscribers(scene_channel_), core_.HasSubscribers(tf_channel_));
  if (scene_.scene().malformed() != malformed_before) ++stats_.undecoded;
  ++stats_.samples;
  stats_.rig_time_ns = scene_.rig_time_ns();
  stats_.scenes = scene_.scenes();
  const int64_t log_time = std::max<int64_t>(0, r.stamp_ns.value_or(stats_.rig_time_ns));
  core_.Publish(topic_channels_[topic_index], static_cast<uint64_t>(log_time), cdr);
  if (stats_.rig_time_ns - last_time_frame_ns_ >= options_.min_time_step_ns) {
    last_time_frame_ns_ = stats_.rig_time_ns;
    core_.PublishTime(static_cast<uint64_t>(std::max<int64_t>(0, stats_.rig_time_ns)));
  }
  for (const auto& m : scene_out_) {
    const uint32_t ch = m.channel == scene::SceneMessage::Channel::kScene ? scene_channel_ : tf_channel_;
    core_.Publish(ch, static_cast<uint64_t>(std::max<int64_t>(0, m.log_time_ns)), Bytes(m.json));
  }
}

}  // namespace rockex::foxglove
