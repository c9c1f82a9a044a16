// The scene channels of one rig as a stream of messages: RigScene fed with
// every rig sample, and the rule for when the scene and transforms are
// written. One rule for the live view (the Foxglove bridge) and the
// recordings (the recorder's --with-scene), so both show the same scene.
//
// Feed, per sample of a rig topic:
//   - the rig clock is the largest rig stamp seen (RigScene::FeedResult);
//   - when something drawn changed, a SceneUpdate ("/<rig>/scene") and the
//     transforms ("/<rig>/tf") are appended to `out`, at most once per
//     min_interval (wall clock) for the fast pose streams, at once for the
//     per-step topics (RockEstimate, ControllerState, EpisodeEvent,
//     rr/SimReset); every message's log time is the rig clock.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rig_schema/rig_schema.h"
#include "scene/rig_scene.h"

namespace rockex::scene {

// The two scene channels as channel specs of rig `rig`: [0] "scene"
// (foxglove.SceneUpdate), [1] "tf" (foxglove.FrameTransform), both message
// encoding json with their JSON Schema (schema encoding jsonschema); their
// channel topics (rig_schema::ChannelTopic) are SceneTopic / TransformTopic.
std::vector<rig_schema::TopicSpec> SceneTopicSpecs(const std::string& rig);

struct SceneMessage {
  enum class Channel { kScene, kTransform } channel = Channel::kScene;
  int64_t log_time_ns = 0;  // rig time
  std::string json;
};

struct SceneStreamOptions {
  std::chrono::nanoseconds min_interval = std::chrono::milliseconds(50);
  std::function<std::chrono::steady_clock::time_point()> clock = [] { return std::chrono::steady_clock::now(); };
};

class SceneStream {
 public:
  explicit SceneStream(std::string rig, SceneStreamOptions options = {});

  // Feeds one sample; appends the scene messages due now to `out` (when
  // `want_scene` / `want_transforms`: callers with nobody to send one to
  // skip building it). Returns what the scene decoded.
  RigScene::FeedResult Feed(std::string_view dds_topic, std::span<const uint8_t> cdr, std::vector<SceneMessage>& out,
                            bool want_scene = true, bool want_transforms = true);

  int64_t rig_time_ns() const { return rig_time_ns_; }
  uint64_t scenes() const { return scenes_; }
  const RigScene& scene() const { return scene_; }

 private:
  RigScene scene_;
  SceneStreamOptions options_;
  int64_t rig_time_ns_ = 0;
  bool pending_ = false;
  std::chrono::steady_clock::time_point last_{};
  uint64_t scenes_ = 0;
};

}  // namespace rockex::scene
