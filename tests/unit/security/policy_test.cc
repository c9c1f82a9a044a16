// Identities by program and rig; least-privilege rules; the XML documents.
#include <gtest/gtest.h>

#include "security/identity.h"
#include "security/policy.h"

namespace rockex::security {
namespace {

TEST(Identity, EachProcessTakesItsOwn) {
  EXPECT_EQ(IdentityFor("/usr/local/bin/rockex-arm_driver", "", "rig1"), "rig1/arm_driver");
  EXPECT_EQ(IdentityFor("rockex-optimizer", "", "rig2"), "rig2/optimizer");
  EXPECT_EQ(IdentityFor("rockex-model_server", "", "rig1"), "compute/model_server");
  EXPECT_EQ(IdentityFor("rockex-foxglove_bridge", "", "rig1"), "observer");
  EXPECT_EQ(IdentityFor("rockex", "campaign", "rig1"), "operator");
  EXPECT_EQ(IdentityFor("rockex", "collect", "rig1"), "collector");
  EXPECT_EQ(IdentityFor("rockex", "learn", "rig1"), "operator");
  EXPECT_EQ(IdentityFor("rockex", "topics", "rig1"), "observer");
  EXPECT_EQ(IdentityFor("rockex", "echo", "rig1"), "observer");
  EXPECT_EQ(IdentityFor("rockex", "bench-control", "rig1"), "bench");
  EXPECT_EQ(IdentityFor("model_peer", "", "rig1"), std::nullopt);
  EXPECT_EQ(FileStem("rig1/arm_driver"), "rig1.arm_driver");
}

const Role& Find(const std::vector<Role>& roles, const std::string& id) {
  for (const auto& r : roles) {
    if (r.identity == id) return r;
  }
  throw std::runtime_error("no role " + id);
}

TEST(Policy, OnlyTheRigsOptimizerAndTheCollectorCommandItsArm) {
  const auto roles = Roles({"rig1", "rig2"});
  for (const auto& r : roles) {
    const bool may = Allows(r, "BucketCommand", "rig/rig1", true);
    EXPECT_EQ(may, r.identity == "rig1/optimizer" || r.identity == "collector") << r.identity;
  }
  EXPECT_TRUE(Allows(Find(roles, "rig1/arm_driver"), "BucketCommand", "rig/rig1", false));
  EXPECT_FALSE(Allows(Find(roles, "rig1/arm_driver"), "BucketCommand", "rig/rig2", false));
  EXPECT_TRUE(Allows(Find(roles, "rig1/arm_driver"), "BucketState", "rig/rig1", true));
}

TEST(Policy, OnlyTheModelServerAnswersPredictions) {
  const auto roles = Roles({"rig1"});
  for (const auto& r : roles) {
    EXPECT_EQ(Allows(r, "rr/Predict", "model", true), r.identity == "compute/model_server") << r.identity;
  }
  EXPECT_TRUE(Allows(Find(roles, "rig1/estimator"), "rq/Predict", "model", true));
  EXPECT_TRUE(Allows(Find(roles, "rig1/optimizer"), "rr/Predict", "model", false));
}

TEST(Policy, ReadOnlyIdentitiesPublishNothingAndTheOperatorLittle) {
  const auto roles = Roles({"rig1"});
  for (const char* id : {"observer", "rig1/recorder"}) {
    for (const auto& g : Find(roles, id).grants) EXPECT_TRUE(g.publish.empty()) << id;
  }
  EXPECT_TRUE(Allows(Find(roles, "observer"), "GroundTruth", "rig/rig1", false));
  EXPECT_FALSE(Allows(Find(roles, "rig1/recorder"), "ModelStatus", "model", false));
  const Role& op = Find(roles, "operator");
  EXPECT_TRUE(Allows(op, "rq/SimReset", "rig/rig1", true));
  EXPECT_TRUE(Allows(op, "EpisodeEvent", "rig/rig1", true));
  EXPECT_FALSE(Allows(op, "BucketCommand", "rig/rig1", true));
  const Role& collector = Find(roles, "collector");
  EXPECT_TRUE(Allows(collector, "BucketCommand", "rig/rig1", true));
  EXPECT_TRUE(Allows(collector, "rq/SimReset", "rig/rig1", true));
  EXPECT_FALSE(Allows(collector, "rq/ModelReload", "model", true));
  EXPECT_FALSE(Allows(op, "GroundTruth", "rig/rig1", true));
  EXPECT_FALSE(Allows(op, "RockPose", "rig/rig1", true));
  EXPECT_FALSE(Allows(op, "rr/Predict", "model", true));
}

TEST(Policy, EveryCriterionNamesItsPartitionsAndDefaultIsDeny) {
  const auto roles = Roles({"rig1"});
  const std::string xml =
      PermissionsXml(Find(roles, "rig1/optimizer"), "CN=rig1.optimizer,O=rockex", {3, 3}, "2026-01-01T00:00:00",
                     "2027-01-01T00:00:00");
  std::size_t criteria = 0, partitions = 0;
  for (std::size_t at = 0; (at = xml.find("<topics>", at)) != std::string::npos; ++at) ++criteria;
  for (std::size_t at = 0; (at = xml.find("<partitions><partition>", at)) != std::string::npos; ++at) ++partitions;
  EXPECT_EQ(criteria, 4u);  // publish + subscribe in rig/rig1 and in model
  EXPECT_EQ(partitions, criteria);
  EXPECT_NE(xml.find("<subject_name>CN=rig1.optimizer,O=rockex</subject_name>"), std::string::npos);
  EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  EXPECT_EQ(xml.find("<deny_rule>"), std::string::npos);
  EXPECT_NE(xml.find("<min>3</min><max>3</max>"), std::string::npos);
}

TEST(Policy, GovernanceProtectsDiscoveryAndData) {
  const std::string enc = GovernanceXml({5, 9}, Protection::kEncrypt);
  EXPECT_NE(enc.find("<min>5</min><max>9</max>"), std::string::npos);
  EXPECT_NE(enc.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(enc.find("<discovery_protection_kind>ENCRYPT"), std::string::npos);
  EXPECT_NE(enc.find("<data_protection_kind>ENCRYPT"), std::string::npos);
  const std::string sign = GovernanceXml({5, 9}, Protection::kSign);
  EXPECT_NE(sign.find("<data_protection_kind>SIGN"), std::string::npos);
  EXPECT_NE(sign.find("<discovery_protection_kind>ENCRYPT"), std::string::npos);
}

TEST(Policy, BadInputIsRefusedWithAReason) {
  EXPECT_THROW(Roles({}), std::invalid_argument);
  EXPECT_THROW(Roles({"rig 1"}), std::invalid_argument);
  EXPECT_EQ(ParseDomains("7").min, 7);
  EXPECT_EQ(ParseDomains("5-9").max, 9);
  EXPECT_THROW(ParseDomains("231"), std::invalid_argument);  // Cyclone's access control stops at 230
  EXPECT_THROW(ParseDomains("9-5"), std::invalid_argument);
  EXPECT_THROW(ParseDomains("x"), std::invalid_argument);
  EXPECT_THROW(ParseProtection("none"), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::security
