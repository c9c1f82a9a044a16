// One rig's traffic into the bridge: a channel per rig topic (the rig_schema
// source: cdr with the omgidl schema, as the recorder writes them), plus the
// derived scene ("/<rig>/scene", foxglove.SceneUpdate) and transforms
// ("/<rig>/tf", foxglove.FrameTransform), both JSON.
//
// OnSample, per DDS sample of topic i, in order:
//   1. decode what the scene needs (scene::RigScene::Feed); the rig clock
//      is the largest rig stamp seen (BucketState, RockPose, ...);
//   2. publish the CDR bytes unchanged on topic i's channel, log time = the
//      sample's own rig stamp, or the rig clock for types without one;
//   3. a time frame when the rig clock moved on by min_time_step;
//   4. the scene and transforms when scene::SceneStream says they are due
//      (the rule the recorder's --with-scene uses too), if subscribed.
// Nothing here blocks: the core queues and drops.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "rig_schema/rig_schema.h"
#include "scene/scene_stream.h"
#include "services/foxglove_bridge/bridge_core.h"

namespace rockex::foxglove {

struct RigFeedOptions {
  std::chrono::nanoseconds min_scene_interval = std::chrono::milliseconds(50);
  int64_t min_time_step_ns = 10'000'000;
  std::function<std::chrono::steady_clock::time_point()> clock = [] { return std::chrono::steady_clock::now(); };
};

struct RigFeedStats {
  uint64_t samples = 0;
  uint64_t scenes = 0;
  uint64_t undecoded = 0;  // samples of a drawn/stamped type whose bytes did not decode
  int64_t rig_time_ns = 0;
};

class RigFeed {
 public:
  // Adds the rig's channels to `core` (which must outlive the feed).
  RigFeed(BridgeCore& core, std::string rig, std::vector<rig_schema::TopicSpec> topics, RigFeedOptions options = {});

  // One sample of topics[topic_index]; throws std::out_of_range for a bad index.
  void OnSample(std::size_t topic_index, std::span<const uint8_t> cdr);

  const RigFeedStats& stats() const { return stats_; }
  uint32_t topic_channel(std::size_t topic_index) const { return topic_channels_.at(topic_index); }
  uint32_t scene_channel() const { return scene_channel_; }
  uint32_t tf_channel() const { return tf_channel_; }
  const std::string& rig() const { return rig_; }

 private:
  BridgeCore& core_;
  std::string rig_;
  std::vector<rig_schema::TopicSpec> topics_;
  RigFeedOptions options_;
  scene::SceneStream scene_;
  std::vector<uint32_t> topic_channels_;
  uint32_t scene_channel_ = 0, tf_channel_ = 0;
  RigFeedStats stats_;
  int64_t last_time_frame_ns_ = -1;
  std::vector<scene::SceneMessage> scene_out_;
};

}  // namespace rockex::foxglove
