// The derived 3-D scene of one rig, for the Foxglove 3-D panel: what the rig's
// DDS samples say, drawn as foxglove.SceneUpdate and foxglove.FrameTransform
// messages (JSON encoding, the JSON Schemas from @foxglove/schemas). No I/O:
// CDR bytes in, JSON text out; the bridge publishes it live and a recording
// may carry it.
//
// Frames: "world" (x forward, z up, y = z cross x: the rig's x-z plane is
// the 3-D plane y = 0);
// "<rig>/bucket" at the BucketState pose (capture point, theta_b), and
// "<rig>/rock" at the RockPose pose (GroundTruth until a valid RockPose
// arrives). A planar angle theta (counter-clockwise from +x toward +z) is
// the rotation by theta about -y: quaternion (0, -sin(theta/2), 0,
// cos(theta/2)). Each transform is stamped with the rig time of the sample
// it came from, and carries that sample's pose exactly.
//
// Entities of the SceneUpdate (ids stable, each replacing its previous one):
//   "bucket"      the plates of sim::DefaultBucket() as line loops, frame <rig>/bucket
//   "rock"        the rock polygon (sim::ResolveRock of the episode's
//                 EpisodeEvent BEGIN: rock id, seed, length), frame <rig>/rock
//   "soil"        the soil surface: the newest SoilProfile of the current
//                 episode as a line strip (rig_sim's 128 heights across the
//                 pit); without one (a real rig measures no soil), the
//                 surface at the rock (SimResetReply, else from GroundTruth:
//                 the rock's lowest point minus its clearance) as a flat line
//                 along x; frame world
//   "prediction"  the GP's predicted next rock position
//                 bucket + u + (x_rb, z_rb) + E[dx_rb, dz_rb] (RockEstimate
//                 mean, ControllerState u and predicted_mean) as a sphere, and
//                 its 2-sigma ellipse of Sigma_xz + diag(predicted_variance)
//                 as a line loop, frame world
//   "command"     the chosen command as an arrow from the bucket's capture
//                 point along phi, shaft 10 x dL_b (dL_b <= 0.02 m is too
//                 short to see), frame world
//   "stage"       text: stage, step, r_R, J, NIS, lambda estimate, frame world
// An entity whose inputs have not arrived, or are not finite, is left out
// (JSON has no NaN).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "dds/types.h"
#include "rig/episode_tracker.h"
#include "sim/polygon.h"

namespace rockex::scene {

inline constexpr const char* kSceneSchemaName = "foxglove.SceneUpdate";
inline constexpr const char* kTransformSchemaName = "foxglove.FrameTransform";
inline constexpr const char* kJsonSchemaEncoding = "jsonschema";
inline constexpr const char* kJsonMessageEncoding = "json";
inline constexpr const char* kWorldFrame = "world";

const char* SceneUpdateJsonSchema();
const char* FrameTransformJsonSchema();

// "/<rig>/scene" and "/<rig>/tf".
std::string SceneTopic(const std::string& rig);
std::string TransformTopic(const std::string& rig);
std::string BucketFrame(const std::string& rig);
std::string RockFrame(const std::string& rig);

class RigScene {
 public:
  explicit RigScene(std::string rig);

  struct FeedResult {
    bool decoded = false;             // false: unknown topic or bytes that did not decode
    std::optional<int64_t> stamp_ns;  // the sample's rig time, when its type carries one
    bool scene_changed = false;       // something drawn changed
    bool transforms_changed = false;  // the bucket or rock pose changed
  };
  // One sample of rig topic `dds_topic` (CDR with its encapsulation header).
  // Malformed bytes are counted and ignored, never thrown.
  FeedResult Feed(std::string_view dds_topic, std::span<const uint8_t> cdr);

  // The scene now, stamped `stamp_ns` (rig time).
  std::string SceneUpdateJson(int64_t stamp_ns) const;
  // The bucket and rock transforms (those known), each stamped with its sample's time.
  std::vector<std::string> FrameTransformJson() const;

  uint64_t malformed() const { return malformed_; }
  const std::string& rig() const { return rig_; }

 private:
  std::string rig_;
  std::optional<rockex_BucketState> bucket_;
  std::optional<rockex_RockPose> rock_pose_;
  std::optional<rockex_GroundTruth> truth_;
  std::optional<rockex_RockEstimate> estimate_;
  std::optional<rockex_ControllerState> controller_;
  std::optional<double> soil_z_m_;
  std::optional<rockex_SoilProfile> soil_profile_;  // the newest, of the current episode (by stamp)
  rig::EpisodeTracker episodes_;  // which BEGIN starts a new scene
  sim::Polygon2 rock_polygon_m_;
  std::string rock_id_;
  uint64_t malformed_ = 0;
};

}  // namespace rockex::scene
