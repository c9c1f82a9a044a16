// The catalogue's reader QoS (dds::ReaderQos, what `rockex echo` uses)
// matches every topic's writers as the services create them, in process: a
// reader that asked for transient-local on a volatile writer's topic (echo's
// old QoS) never matched, and NewRequestedIncompatibleQos names DURABILITY.
#include <gtest/gtest.h>
#include <unistd.h>

#include <map>

#include "dds/catalog.h"
#include "dds/endpoint.h"
#include "dds/json.h"
#include "process.h"

namespace rockex::dds {
namespace {
using namespace std::chrono_literals;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared
std::string Partition() { return "rig/catalog" + std::to_string(getpid()); }

// The QoS each topic's writers are created with (services' mains, rpc_client.h, rpc_server.h);
// where several writers differ only in depth, one stands for them.
Qos WriterQosOf(const std::string& topic) {
  static const std::map<std::string, Qos> qos = {
      {"RockPose", profile::Sensor()},                 // mocap_bridge
      {"BucketState", profile::Sensor(64)},            // arm_driver
      {"ArmFeedback", profile::Sensor(64)},            // rig_sim
      {"GroundTruth", profile::Sensor(1024)},          // rig_sim
      {"BucketCommand", profile::Command()},           // optimizer, collect, campaign
      {"ArmSetpoint", profile::Command()},             // arm_driver
      {"EpisodeEvent", profile::Status(8)},            // rig_sim, collect
      {"SoilProfile", profile::Status(1)},             // rig_sim
      {"RockEstimate", profile::Status(4)},            // estimator
      {"ControllerState", profile::Status(16)},        // optimizer
      {"ModelStatus", profile::Status(1)},             // model_server
  };
  if (auto it = qos.find(topic); it != qos.end()) return it->second;
  if (topic.rfind("rq/", 0) == 0) return profile::RpcRequest();
  return profile::RpcReply();
}

struct RawWriterEntity {
  Entity topic, publisher, writer;
  RawWriterEntity(const Participant& p, const TopicEntry& e, const std::string& partition) {
    topic = Entity(detail::CreateTopic(p, e.descriptor, e.topic));
    publisher = Entity(detail::CreatePublisher(p, partition));
    writer = Entity(Check(dds_create_writer(publisher.get(), topic.get(), WriterQosOf(e.topic).get(), nullptr),
                          "writer " + e.topic));
  }
};

TEST(CatalogQos, ReaderQosMatchesTheWritersOfEveryTopic) {
  Participant p(Domain());
  for (const TopicEntry& e : Catalog()) {
    const std::string partition = e.model_partition ? kModelPartition : Partition();
    RawWriterEntity w(p, e, partition);
    auto reader = e.make_reader(p, partition, ReaderQos(e, 256));
    ASSERT_TRUE(detail::WaitForMatches(reader->reader(), false, 1, 5s)) << e.topic << " did not match its writer";
    EXPECT_EQ(NewRequestedIncompatibleQos(reader->reader()), std::nullopt) << e.topic;
    // --volatile (history = false) matches too.
    auto plain = e.make_reader(p, partition, ReaderQos(e, 16, false));
    EXPECT_TRUE(detail::WaitForMatches(plain->reader(), false, 1, 5s)) << e.topic;
  }
}

TEST(CatalogQos, StatusTopicsGiveALateReaderTheWritersHistory) {
  Participant p(Domain());
  Writer<rockex_EpisodeEvent> w(p, Partition(), profile::Status(8));
  Owned<rockex_EpisodeEvent> ev;
  ev->episode = 7;
  CopyString(ev->rock_id, "train_small");
  w.Write(*ev);
  const TopicEntry* e = FindTopic("EpisodeEvent");
  ASSERT_NE(e, nullptr);
  auto reader = e->make_reader(p, Partition(), ReaderQos(*e, 256));
  std::vector<nlohmann::json> got;
  for (int i = 0; i < 300 && got.empty(); ++i) {
    got = reader->Take();
    if (got.empty()) std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0]["episode"], 7);
}

TEST(CatalogQos, ATransientLocalReaderOnASensorTopicIsRefusedForDurability) {
  Participant p(Domain());
  const TopicEntry* e = FindTopic("BucketState");
  ASSERT_NE(e, nullptr);
  RawWriterEntity w(p, *e, Partition());
  auto reader = e->make_reader(p, Partition(), profile::Status(256));  // echo's QoS before issue 17
  std::optional<IncompatibleQos> bad;
  for (int i = 0; i < 300 && !bad; ++i) {
    bad = NewRequestedIncompatibleQos(reader->reader());
    if (!bad) std::this_thread::sleep_for(10ms);
  }
  ASSERT_TRUE(bad.has_value()) << "no incompatible-QoS status";
  EXPECT_EQ(bad->last_policy, "DURABILITY");
  EXPECT_EQ(bad->total_count, 1u);
  EXPECT_EQ(detail::CurrentMatches(reader->reader(), false), 0u);
  EXPECT_EQ(NewRequestedIncompatibleQos(reader->reader()), std::nullopt);  // read once, reported once
}

TEST(CatalogQos, PolicyNames) {
  EXPECT_EQ(QosPolicyName(DDS_DURABILITY_QOS_POLICY_ID), "DURABILITY");
  EXPECT_EQ(QosPolicyName(DDS_RELIABILITY_QOS_POLICY_ID), "RELIABILITY");
  EXPECT_EQ(QosPolicyName(static_cast<dds_qos_policy_id_t>(999)), "policy 999");
}

}  // namespace
}  // namespace rockex::dds
