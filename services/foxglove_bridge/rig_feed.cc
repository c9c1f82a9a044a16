#include "services/foxglove_bridge/rig_feed.h"

#include <algorithm>

namespace rockex::foxglove {
namespace {

std::span<const uint8_t> Bytes(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

// Topics that change once per control step: drawn as soon as they arrive.
bool PerStep(const std::string& topic) {
  return topic == "RockEstimate" || topic == "ControllerState" || topic == "EpisodeEvent" || topic == "rr/SimReset";
}

}  // namespace

RigFeed::RigFeed(BridgeCore& core, std::string rig, std::vector<rig_schema::TopicSpec> topics, RigFeedOptions options)
    : core_(core), rig_(std::move(rig)), topics_(std::move(topics)), options_(std::move(options)), scene_(rig_) {
  for (const auto& t : topics_) {
    topic_channels_.push_back(core_.AddChannel(Channel{0, rig_schema::ChannelTopic(rig_, t.dds_topic),
                                                       rig_schema::kMessageEncoding, t.type_name, t.idl_text,
                                                       rig_schema::kSchemaEncoding}));
  }
  scene_channel_ = core_.AddChannel(Channel{0, scene::SceneTopic(rig_), scene::kJsonMessageEncoding,
                                            scene::kSceneSchemaName, scene::SceneUpdateJsonSchema(),
                                            scene::kJsonSchemaEncoding});
  tf_channel_ = core_.AddChannel(Channel{0, scene::TransformTopic(rig_), scene::kJsonMessageEncoding,
                                         scene::kTransformSchemaName, scene::FrameTransformJsonSchema(),
                                         scene::kJsonSchemaEncoding});
}

void RigFeed::OnSample(std::size_t topic_index, std::span<const uint8_t> cdr) {
  const auto& topic = topics_.at(topic_index).dds_topic;
  const uint64_t malformed_before = scene_.malformed();
  const scene::RigScene::FeedResult r = scene_.Feed(topic, cdr);
  if (scene_.malformed() != malformed_before) ++stats_.undecoded;
  ++stats_.samples;
  if (r.stamp_ns) stats_.rig_time_ns = std::max(stats_.rig_time_ns, *r.stamp_ns);
  const int64_t log_time = std::max<int64_t>(0, r.stamp_ns.value_or(stats_.rig_time_ns));
  core_.Publish(topic_channels_[topic_index], static_cast<uint64_t>(log_time), cdr);
  if (stats_.rig_time_ns - last_time_frame_ns_ >= options_.min_time_step_ns) {
    last_time_frame_ns_ = stats_.rig_time_ns;
    core_.PublishTime(static_cast<uint64_t>(std::max<int64_t>(0, stats_.rig_time_ns)));
  }
  if (r.scene_changed || r.transforms_changed) scene_pending_ = true;
  if (!scene_pending_) return;
  const auto now = options_.clock();
  if (PerStep(topic) || now - last_scene_ >= options_.min_scene_interval) {
    last_scene_ = now;
    EmitScene();
  }
}

void RigFeed::EmitScene() {
  scene_pending_ = false;
  ++stats_.scenes;
  const auto t = static_cast<uint64_t>(std::max<int64_t>(0, stats_.rig_time_ns));
  if (core_.HasSubscribers(scene_channel_)) core_.Publish(scene_channel_, t, Bytes(scene_.SceneUpdateJson(stats_.rig_time_ns)));
  if (core_.HasSubscribers(tf_channel_)) {
    for (const auto& tf : scene_.FrameTransformJson()) core_.Publish(tf_channel_, t, Bytes(tf));
  }
}

}  // namespace rockex::foxglove
