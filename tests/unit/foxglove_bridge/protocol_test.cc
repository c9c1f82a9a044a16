// The Foxglove WebSocket protocol v1 frames this bridge writes, and its
// parsing of client text frames (well-formed and hostile).
#include "services/foxglove_bridge/protocol.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace rockex::foxglove {
namespace {

using nlohmann::json;

uint64_t Le(const std::string& s, std::size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(s[at + i])) << (8 * i);
  return v;
}

TEST(Protocol, MessageDataFrameIsOpcodeSubscriptionTimeThenPayload) {
  const std::vector<uint8_t> payload{0xde, 0xad, 0xbe};
  const std::string f = MessageDataFrame(0x01020304, 0x1122334455667788ULL, payload);
  ASSERT_EQ(f.size(), 1u + 4 + 8 + 3);
  EXPECT_EQ(static_cast<uint8_t>(f[0]), 0x01);
  EXPECT_EQ(Le(f, 1, 4), 0x01020304u);
  EXPECT_EQ(Le(f, 5, 8), 0x1122334455667788ULL);
  EXPECT_EQ(static_cast<uint8_t>(f[13]), 0xde);
  EXPECT_EQ(static_cast<uint8_t>(f[15]), 0xbe);
}

TEST(Protocol, TimeFrameIsOpcodeTwoAndLittleEndianNanoseconds) {
  const std::string f = TimeFrame(1'500'000'000ULL);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_EQ(static_cast<uint8_t>(f[0]), 0x02);
  EXPECT_EQ(Le(f, 1, 8), 1'500'000'000ULL);
}

TEST(Protocol, ServerInfoAdvertiseAndStatusCarryTheSpecFields) {
  const json info = json::parse(ServerInfoJson({"bridge", true, {{"rigs", "rig1"}}, "42"}));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_EQ(info["metadata"]["rigs"], "rig1");
  EXPECT_EQ(info["sessionId"], "42");
  const json adv = json::parse(AdvertiseJson({{7, "/rig1/BucketState", "cdr", "rockex::BucketState", "module x {};", "omgidl"}}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  EXPECT_EQ(adv["channels"][0]["id"], 7);
  EXPECT_EQ(adv["channels"][0]["encoding"], "cdr");
  EXPECT_EQ(adv["channels"][0]["schemaName"], "rockex::BucketState");
  EXPECT_EQ(adv["channels"][0]["schemaEncoding"], "omgidl");
  EXPECT_EQ(adv["channels"][0]["schema"], "module x {};");
  const json st = json::parse(StatusJson(StatusLevel::kError, "bad"));
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_EQ(st["message"], "bad");
  EXPECT_EQ(json::parse(UnadvertiseJson({1, 2}))["channelIds"], json::array({1, 2}));
}

TEST(Protocol, ParsesSubscribeAndUnsubscribe) {
  const auto s = ParseClientText(R"({"op":"subscribe","subscriptions":[{"id":0,"channelId":3},{"id":4294967295,"channelId":5}]})");
  ASSERT_TRUE(s.message) << s.error;
  const auto& sub = std::get<Subscribe>(*s.message);
  ASSERT_EQ(sub.subscriptions.size(), 2u);
  EXPECT_EQ(sub.subscriptions[1].id, 4294967295u);
  EXPECT_EQ(sub.subscriptions[1].channel_id, 5u);
  const auto u = ParseClientText(R"({"op":"unsubscribe","subscriptionIds":[0,1]})");
  ASSERT_TRUE(u.message) << u.error;
  EXPECT_EQ(std::get<Unsubscribe>(*u.message).subscription_ids, (std::vector<uint32_t>{0, 1}));
  const auto other = ParseClientText(R"({"op":"getParameters","parameterNames":[]})");
  ASSERT_TRUE(other.message);
  EXPECT_EQ(std::get<UnsupportedOp>(*other.message).op, "getParameters");
}

TEST(Protocol, MalformedClientTextIsAnErrorNotAnException) {
  const std::vector<std::string> bad = {
      "",
      "not json",
      "[1,2,3]",
      "{}",
      R"({"op":5})",
      R"({"op":"subscribe"})",
      R"({"op":"subscribe","subscriptions":{}})",
      R"({"op":"subscribe","subscriptions":[1]})",
      R"({"op":"subscribe","subscriptions":[{"id":-1,"channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":4294967296,"channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":1.5,"channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":"1","channelId":1}]})",
      R"({"op":"subscribe","subscriptions":[{"id":1e400,"channelId":1}]})",
      R"({"op":"unsubscribe","subscriptionIds":[null]})",
      std::string(100000, '[') + std::string(100000, ']'),
      "{\"op\":\"subscribe\xff\xfe\"",
      std::string("{\"op\":\"sub\0scribe\"}", 19),
  };
  for (const auto& text : bad) {
    const auto r = ParseClientText(text);
    EXPECT_FALSE(r.message.has_value() && !std::holds_alternative<UnsupportedOp>(*r.message))
        << "accepted: " << text.substr(0, 80);
    if (!r.message) {
      EXPECT_FALSE(r.error.empty());
    }
  }
}

}  // namespace
}  // namespace rockex::foxglove
