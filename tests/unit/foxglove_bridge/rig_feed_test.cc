// RigFeed and the derived scene: rig samples in (CDR as DDS carries them),
// channels out: the bytes unchanged at rig time, the scene and transforms
// with the poses they came from.
#include "services/foxglove_bridge/rig_feed.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>
#include <nlohmann/json.hpp>

#include "unit/recorder/test_cdr.h"

namespace rockex::foxglove {
namespace {

using nlohmann::json;
using recorder::test::EncodeCdr;

struct Received {
  uint64_t log_time;
  std::string payload;
};

class RigFeedTest : public ::testing::Test {
 protected:
  RigFeedTest() : core_({"b", true, {}, "1"}, {4096, 256}) {
    options_.clock = [this] { return now_; };
    feed_ = std::make_unique<RigFeed>(core_, "rig7", rig_schema::ToTopicSpecs(rig_schema::RigTopicEntries(), "rig7"),
                                      options_);
    client_ = core_.Connect("test", {});
    json subs = json::array();
    for (const auto& ch : core_.channels()) subs.push_back({{"id", ch.id}, {"channelId", ch.id}});
    core_.OnText(client_, json{{"op", "subscribe"}, {"subscriptions", subs}}.dump());
    Frames();
  }
  std::size_t Index(const std::string& topic) {
    const auto specs = rig_schema::ToTopicSpecs(rig_schema::RigTopicEntries(), "rig7");
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (specs[i].dds_topic == topic) return i;
    }
    throw std::runtime_error("no topic " + topic);
  }
  template <class T>
  void Feed(const std::string& topic, const T& sample) {
    feed_->OnSample(Index(topic), EncodeCdr(sample));
  }
  // Messages per channel id (subscription id == channel id here), and time frames.
  std::map<uint32_t, std::vector<Received>> Frames() {
    std::map<uint32_t, std::vector<Received>> out;
    while (auto f = core_.Pop(client_)) {
      if (!f->binary) continue;
      if (static_cast<uint8_t>(f->data[0]) == 0x02) {
        times_.push_back(Le(f->data, 1, 8));
        continue;
      }
      out[static_cast<uint32_t>(Le(f->data, 1, 4))].push_back({Le(f->data, 5, 8), f->data.substr(13)});
    }
    return out;
  }
  static uint64_t Le(const std::string& s, std::size_t at, int n) {
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(s[at + i])) << (8 * i);
    return v;
  }
  static rockex_BucketState Bucket(int64_t stamp, double x, double z, double theta) {
    rockex_BucketState b{};
    b.stamp_ns = stamp;
    b.x_m = x;
    b.z_m = z;
    b.theta_rad = theta;
    return b;
  }

  BridgeCore core_;
  RigFeedOptions options_;
  std::chrono::steady_clock::time_point now_{std::chrono::seconds(100)};
  std::unique_ptr<RigFeed> feed_;
  BridgeCore::ClientId client_ = 0;
  std::vector<uint64_t> times_;
};

TEST_F(RigFeedTest, AdvertisesEveryRigTopicAsCdrWithItsIdlAndTheSceneAsJson) {
  const auto channels = core_.channels();
  const auto specs = rig_schema::ToTopicSpecs(rig_schema::RigTopicEntries(), "rig7");
  ASSERT_EQ(channels.size(), specs.size() + 2);
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& ch = channels[i];
    EXPECT_EQ(ch.topic, "/rig7/" + specs[i].dds_topic);
    EXPECT_EQ(ch.encoding, "cdr");
    EXPECT_EQ(ch.schema_encoding, "omgidl");
    EXPECT_EQ(ch.schema_name, specs[i].type_name);
    EXPECT_EQ(ch.schema, specs[i].idl_text);
    EXPECT_FALSE(ch.schema.empty());
  }
  EXPECT_EQ(channels[specs.size()].topic, "/rig7/scene");
  EXPECT_EQ(channels[specs.size()].schema_name, "foxglove.SceneUpdate");
  EXPECT_EQ(json::parse(channels[specs.size()].schema)["title"], "foxglove.SceneUpdate");
  EXPECT_EQ(channels[specs.size() + 1].schema_name, "foxglove.FrameTransform");
  EXPECT_EQ(channels[specs.size() + 1].schema_encoding, "jsonschema");
}

TEST_F(RigFeedTest, ForwardsTheBytesUnchangedAtRigTimeAndTheBucketTransformHasThePose) {
  const auto bs = Bucket(2'500'000'000, 0.31, 0.12, 0.2);
  Feed("BucketState", bs);
  auto frames = Frames();
  const uint32_t ch = feed_->topic_channel(Index("BucketState"));
  ASSERT_EQ(frames[ch].size(), 1u);
  EXPECT_EQ(frames[ch][0].log_time, 2'500'000'000u);
  const auto bytes = EncodeCdr(bs);
  EXPECT_EQ(frames[ch][0].payload, std::string(bytes.begin(), bytes.end()));
  ASSERT_EQ(frames[feed_->tf_channel()].size(), 1u);
  const json tf = json::parse(frames[feed_->tf_channel()][0].payload);
  EXPECT_EQ(tf["child_frame_id"], "rig7/bucket");
  EXPECT_EQ(tf["parent_frame_id"], "world");
  EXPECT_EQ(tf["translation"]["x"].get<double>(), 0.31);
  EXPECT_EQ(tf["translation"]["z"].get<double>(), 0.12);
  EXPECT_EQ(tf["timestamp"]["sec"], 2);
  EXPECT_EQ(tf["timestamp"]["nsec"], 500000000);
  // theta about -y: q = (0, -sin(theta/2), 0, cos(theta/2)).
  EXPECT_NEAR(tf["rotation"]["y"].get<double>(), -std::sin(0.1), 1e-15);
  EXPECT_NEAR(tf["rotation"]["w"].get<double>(), std::cos(0.1), 1e-15);
  ASSERT_EQ(frames[feed_->scene_channel()].size(), 1u);
  const json scene = json::parse(frames[feed_->scene_channel()][0].payload);
  ASSERT_GE(scene["entities"].size(), 1u);
  EXPECT_EQ(scene["entities"][0]["id"], "bucket");
  EXPECT_EQ(scene["entities"][0]["frame_id"], "rig7/bucket");
  EXPECT_GE(scene["entities"][0]["lines"].size(), 3u);
  EXPECT_FALSE(times_.empty());
  EXPECT_EQ(times_.back(), 2'500'000'000u);
}

TEST_F(RigFeedTest, FastPoseStreamsAreDrawnAtMostOncePerInterval) {
  for (int i = 0; i < 10; ++i) Feed("BucketState", Bucket(1000 + i, 0.1 * i, 0, 0));
  auto frames = Frames();
  EXPECT_EQ(frames[feed_->topic_channel(Index("BucketState"))].size(), 10u);  // every sample forwarded
  EXPECT_EQ(frames[feed_->scene_channel()].size(), 1u);                      // one scene in the interval
  now_ += std::chrono::milliseconds(60);
  Feed("BucketState", Bucket(2000, 1, 0, 0));
  EXPECT_EQ(Frames()[feed_->scene_channel()].size(), 1u);
}

TEST_F(RigFeedTest, TheSceneShowsRockPredictionEllipseCommandAndStage) {
  rockex_EpisodeEvent ev{};
  ev.kind = rockex_EPISODE_BEGIN;
  ev.episode = 3;
  std::strcpy(ev.rock_id, "train_small");
  ev.rock_length_m = 0.10;
  Feed("EpisodeEvent", ev);
  Feed("BucketState", Bucket(1'000'000'000, 0.20, 0.05, 0.0));
  rockex_RockPose rp{};
  rp.stamp_ns = 1'000'000'000;
  rp.x_m = 0.45;
  rp.z_m = 0.06;
  rp.tracking_valid = true;
  Feed("RockPose", rp);
  rockex_RockEstimate est{};
  est.stamp_ns = 1'000'000'000;
  est.mean[0] = 0.25;
  est.mean[1] = 0.01;
  est.mean[4] = 0.11;
  est.covariance[0] = 1e-4;
  est.covariance[6] = 4e-4;
  est.nis = 1.5;
  Feed("RockEstimate", est);
  rockex_ControllerState cs{};
  cs.stamp_ns = 1'000'000'000;
  cs.stage = rockex_STAGE_ENGAGE;
  cs.note = rockex_DECISION_CONTROLLER;
  cs.step = 4;
  cs.phi_rad = 0.0;
  cs.dl_m = 0.02;
  cs.predicted_mean[0] = -0.01;
  cs.predicted_variance[0] = 0.0;
  cs.predicted_variance[1] = 0.0;
  cs.r_r_m = 0.25;
  cs.cost = 0.07;
  Feed("ControllerState", cs);
  auto frames = Frames();
  ASSERT_FALSE(frames[feed_->scene_channel()].empty());
  const json scene = json::parse(frames[feed_->scene_channel()].back().payload);
  std::map<std::string, json> by_id;
  for (const auto& e : scene["entities"]) by_id[e["id"]] = e;
  for (const char* id : {"bucket", "rock", "prediction", "command", "stage"}) EXPECT_TRUE(by_id.count(id)) << id;
  EXPECT_EQ(by_id["rock"]["frame_id"], "rig7/rock");
  // Predicted rock: bucket + u + x_rb + E[dx_rb] = 0.20 + 0.02 + 0.25 - 0.01.
  const json& sphere = by_id["prediction"]["spheres"][0]["pose"]["position"];
  EXPECT_NEAR(sphere["x"].get<double>(), 0.46, 1e-12);
  EXPECT_NEAR(sphere["z"].get<double>(), 0.06, 1e-12);
  // 2-sigma ellipse: semi-axes 2*0.02 (z) and 2*0.01 (x).
  double max_dx = 0, max_dz = 0;
  for (const auto& p : by_id["prediction"]["lines"][0]["points"]) {
    max_dx = std::max(max_dx, std::abs(p["x"].get<double>() - 0.46));
    max_dz = std::max(max_dz, std::abs(p["z"].get<double>() - 0.06));
  }
  EXPECT_NEAR(max_dx, 0.02, 1e-9);
  EXPECT_NEAR(max_dz, 0.04, 1e-9);
  EXPECT_NEAR(by_id["command"]["arrows"][0]["pose"]["position"]["x"].get<double>(), 0.20, 1e-12);
  const std::string text = by_id["stage"]["texts"][0]["text"];
  EXPECT_NE(text.find("ENGAGE"), std::string::npos);
  EXPECT_NE(text.find("step 4"), std::string::npos);
  EXPECT_EQ(scene.dump().find("null"), std::string::npos);  // no NaN became null
}

// The scene follows the one episode tracker: a repeated BEGIN of the current
// episode (transient-local history, a second publisher) keeps what the
// controller chose; the next episode's BEGIN clears it.
TEST_F(RigFeedTest, OnlyABeginThatBeginsAnEpisodeClearsTheScene) {
  rockex_EpisodeEvent ev{};
  ev.kind = rockex_EPISODE_BEGIN;
  ev.episode = 3;
  ev.stamp_ns = 1'000'000'000;
  std::strcpy(ev.rock_id, "train_small");
  ev.rock_length_m = 0.10;
  Feed("EpisodeEvent", ev);
  rockex_ControllerState cs{};
  cs.stamp_ns = 1'000'000'000;
  cs.stage = rockex_STAGE_ENGAGE;
  cs.note = rockex_DECISION_CONTROLLER;
  cs.step = 4;
  cs.dl_m = 0.02;
  cs.r_r_m = 0.25;
  Feed("ControllerState", cs);
  int64_t t = 1'000'000'000;
  auto entities = [&] {
    now_ += std::chrono::milliseconds(100);
    t += 10'000'000;
    Feed("BucketState", Bucket(t, 0.20, 0.05, 0.0));
    const auto frames = Frames();
    std::set<std::string> ids;
    const auto it = frames.find(feed_->scene_channel());
    if (it == frames.end() || it->second.empty()) return ids;

    const json scene = json::parse(it->second.back().payload);
    for (const auto& e : scene["entities"]) ids.insert(e["id"].get<std::string>());
    return ids;
  };
  EXPECT_TRUE(entities().count("command"));
  Feed("EpisodeEvent", ev);  // the same BEGIN again
  EXPECT_TRUE(entities().count("command")) << "a repeated BEGIN cleared the scene";
  ev.episode = 4;
  ev.stamp_ns = 2'000'000'000;
  Feed("EpisodeEvent", ev);
  EXPECT_FALSE(entities().count("command")) << "the next episode's BEGIN must clear the last one's command";
}

TEST_F(RigFeedTest, UndecodableBytesAreForwardedCountedAndDrawNothing) {
  const std::vector<uint8_t> junk{0x00, 0x01, 0x00, 0x00, 0xff};
  feed_->OnSample(Index("BucketState"), junk);
  feed_->OnSample(Index("ControllerState"), {});
  auto frames = Frames();
  EXPECT_EQ(frames[feed_->topic_channel(Index("BucketState"))].size(), 1u);
  EXPECT_EQ(feed_->stats().undecoded, 2u);
  EXPECT_TRUE(frames[feed_->scene_channel()].empty());
}

TEST_F(RigFeedTest, NonFinitePosesAreNotDrawn) {
  Feed("BucketState", Bucket(5, NAN, 0, 0));
  auto frames = Frames();
  EXPECT_TRUE(frames[feed_->tf_channel()].empty());
  for (const auto& m : frames[feed_->scene_channel()]) EXPECT_EQ(m.payload.find("null"), std::string::npos);
}

}  // namespace
}  // namespace rockex::foxglove
