#include "scene/scene_stream.h"

#include <algorithm>

namespace rockex::scene {
namespace {

// Topics that change once per control step: drawn as soon as they arrive.
bool PerStep(std::string_view topic) {
  return topic == "RockEstimate" || topic == "ControllerState" || topic == "EpisodeEvent" || topic == "rr/SimReset";
}

}  // namespace

std::vector<rig_schema::TopicSpec> SceneTopicSpecs(const std::string& rig) {
  const std::string partition = dds::RigPartition(rig);
  return {{"scene", kSceneSchemaName, SceneUpdateJsonSchema(), partition, kJsonSchemaEncoding, kJsonMessageEncoding},
          {"tf", kTransformSchemaName, FrameTransformJsonSchema(), partition, kJsonSchemaEncoding, kJsonMessageEncoding}};
}

SceneStream::SceneStream(std::string rig, SceneStreamOptions options)
    : scene_(std::move(rig)), options_(std::move(options)) {}

RigScene::FeedResult SceneStream::Feed(std::string_view topic, std::span<const uint8_t> cdr,
                                       std::vector<SceneMessage>& out, bool want_scene, bool want_transforms) {
  const RigScene::FeedResult r = scene_.Feed(topic, cdr);
  if (r.stamp_ns) rig_time_ns_ = std::max(rig_time_ns_, *r.stamp_ns);
  if (r.scene_changed || r.transforms_changed) pending_ = true;
  if (!pending_) return r;
  const auto now = options_.clock();
  if (!PerStep(topic) && now - last_ < options_.min_interval) return r;
  last_ = now;
  pending_ = false;
  ++scenes_;
  if (want_scene) out.push_back({SceneMessage::Channel::kScene, rig_time_ns_, scene_.SceneUpdateJson(rig_time_ns_)});
  if (want_transforms) {
    for (auto& tf : scene_.FrameTransformJson()) {
      out.push_back({SceneMessage::Channel::kTransform, rig_time_ns_, std::move(tf)});
    }
  }
  return r;
}

}  // namespace rockex::scene
