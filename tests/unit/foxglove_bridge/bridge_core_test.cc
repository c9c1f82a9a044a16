// BridgeCore: what each client is sent, in which order, and what a slow,
// stuck or hostile client costs (its own queue only, bounded, oldest dropped).
#include "services/foxglove_bridge/bridge_core.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace rockex::foxglove {
namespace {

using nlohmann::json;

Channel Cdr(const std::string& topic) { return Channel{0, topic, "cdr", "rockex::X", "module rockex {};", "omgidl"}; }

std::vector<Frame> Drain(BridgeCore& core, BridgeCore::ClientId c) {
  std::vector<Frame> out;
  while (auto f = core.Pop(c)) out.push_back(std::move(*f));
  return out;
}

uint64_t LogTime(const Frame& f) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(f.data[5 + i])) << (8 * i);
  return v;
}
uint32_t SubId(const Frame& f) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(static_cast<uint8_t>(f.data[1 + i])) << (8 * i);
  return v;
}

const std::vector<uint8_t> kPayload{1, 2, 3, 4};

TEST(BridgeCore, ConnectSendsServerInfoThenOneAdvertiseOfEveryChannel) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const uint32_t b = core.AddChannel(Cdr("/r/B"));
  EXPECT_NE(a, b);
  const auto c = core.Connect("peer", {});
  const auto frames = Drain(core, c);
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(json::parse(frames[0].data)["op"], "serverInfo");
  const json adv = json::parse(frames[1].data);
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["id"], a);
  EXPECT_EQ(adv["channels"][1]["topic"], "/r/B");
}

TEST(BridgeCore, PublishReachesOnlySubscribersWithTheirSubscriptionId) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const uint32_t b = core.AddChannel(Cdr("/r/B"));
  const auto c1 = core.Connect("1", {});
  const auto c2 = core.Connect("2", {});
  Drain(core, c1);
  Drain(core, c2);
  core.OnText(c1, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 9}, {"channelId", a}}}}}.dump());
  EXPECT_TRUE(core.HasSubscribers(a));
  EXPECT_FALSE(core.HasSubscribers(b));
  core.Publish(a, 123, kPayload);
  core.Publish(b, 124, kPayload);
  const auto f1 = Drain(core, c1);
  ASSERT_EQ(f1.size(), 1u);
  EXPECT_TRUE(f1[0].binary);
  EXPECT_EQ(SubId(f1[0]), 9u);
  EXPECT_EQ(LogTime(f1[0]), 123u);
  EXPECT_EQ(f1[0].data.substr(13), std::string("\x01\x02\x03\x04"));
  EXPECT_TRUE(Drain(core, c2).empty());
  core.OnText(c1, R"({"op":"unsubscribe","subscriptionIds":[9]})");
  core.Publish(a, 125, kPayload);
  EXPECT_TRUE(Drain(core, c1).empty());
}

TEST(BridgeCore, AStuckClientKeepsOnlyTheNewestMessagesAndCountsTheRest) {
  BridgeCore core({"b", false, {}, "1"}, {4, 8});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto stuck = core.Connect("stuck", {});
  const auto fine = core.Connect("fine", {});
  core.OnText(stuck, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  core.OnText(fine, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  Drain(core, fine);
  std::vector<uint64_t> fine_times;
  for (uint64_t t = 0; t < 10; ++t) {
    core.Publish(a, t, kPayload);
    for (const auto& f : Drain(core, fine)) fine_times.push_back(LogTime(f));
  }
  EXPECT_EQ(fine_times.size(), 10u);  // the other client lost nothing
  const auto stats = core.Stats();
  const auto& s = stats[0].id == stuck ? stats[0] : stats[1];
  EXPECT_EQ(s.dropped, 6u);
  EXPECT_EQ(s.queue_depth, 2u + 4u);  // serverInfo + advertise are never dropped
  const auto frames = Drain(core, stuck);
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(json::parse(frames[0].data)["op"], "serverInfo");
  EXPECT_EQ(json::parse(frames[1].data)["op"], "advertise");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(LogTime(frames[2 + i]), 6u + i);  // oldest dropped first
}

TEST(BridgeCore, MalformedAndUnsupportedMessagesGetAnErrorStatusAndTheClientStays) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto c = core.Connect("c", {});
  Drain(core, c);
  core.OnText(c, "}{ garbage");
  core.OnText(c, R"({"op":"advertise","channels":[]})");
  core.OnText(c, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]})");
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  const std::vector<uint8_t> bin{0x01, 0, 0, 0, 0, 7};
  core.OnBinary(c, bin);
  core.OnBinary(c, {});
  const auto frames = Drain(core, c);
  ASSERT_EQ(frames.size(), 6u);
  for (const auto& f : frames) {
    const json st = json::parse(f.data);
    EXPECT_EQ(st["op"], "status");
    EXPECT_EQ(st["level"], 2);
  }
  EXPECT_NE(json::parse(frames[0].data)["message"].get<std::string>().find("malformed"), std::string::npos);
  core.Publish(a, 5, kPayload);  // the valid subscription still works
  ASSERT_EQ(Drain(core, c).size(), 1u);
  EXPECT_EQ(core.Stats()[0].malformed, 6u);
}

TEST(BridgeCore, GarbageFromAClientThatDoesNotReadIsBounded) {
  BridgeCore core({"b", false, {}, "1"}, {4, 8});
  const auto c = core.Connect("c", {});
  for (int i = 0; i < 1000; ++i) core.OnText(c, "nope");
  const auto s = core.Stats()[0];
  EXPECT_EQ(s.queue_depth, 8u);
  EXPECT_EQ(s.dropped_status, 1000u - 7u);  // serverInfo + 7 statuses fill the 8 (no channels: no advertise)
}

TEST(BridgeCore, WakeIsCalledOnceWhenAnIdleClientGetsAFrame) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  int wakes = 0;
  const auto c = core.Connect("c", [&] { ++wakes; });
  EXPECT_EQ(wakes, 1);  // serverInfo queued for an idle client
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  core.Publish(a, 1, kPayload);
  EXPECT_EQ(wakes, 1);  // not idle: the writer has not found the queue empty yet
  Drain(core, c);       // ends on an empty queue: idle again
  core.Publish(a, 2, kPayload);
  core.Publish(a, 3, kPayload);
  EXPECT_EQ(wakes, 2);
}

TEST(BridgeCore, RemovingAChannelUnadvertisesItAndEndsItsSubscriptions) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto c = core.Connect("c", {});
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  Drain(core, c);
  core.RemoveChannel(a);
  core.Publish(a, 1, kPayload);
  const auto frames = Drain(core, c);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(json::parse(frames[0].data)["op"], "unadvertise");
  EXPECT_EQ(json::parse(frames[0].data)["channelIds"], json::array({a}));
  EXPECT_FALSE(core.HasSubscribers(a));
}

TEST(BridgeCore, TimeFramesOnlyWhenDeclaredAndAfterDisconnectNothingIsQueued) {
  BridgeCore with_time({"b", true, {}, "1"}, {});
  const auto c = with_time.Connect("c", {});
  Drain(with_time, c);
  with_time.PublishTime(77);
  const auto frames = Drain(with_time, c);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(static_cast<uint8_t>(frames[0].data[0]), 0x02);
  with_time.Disconnect(c);
  with_time.PublishTime(78);
  with_time.OnText(c, "x");
  EXPECT_FALSE(with_time.Pop(c).has_value());
  EXPECT_EQ(with_time.client_count(), 0u);

  BridgeCore without({"b", false, {}, "1"}, {});
  const auto d = without.Connect("d", {});
  Drain(without, d);
  without.PublishTime(77);
  EXPECT_TRUE(Drain(without, d).empty());
}

TEST(BridgeCore, ZeroLimitsAreRefused) {
  EXPECT_THROW(BridgeCore({"b", false, {}, "1"}, {0, 8}), std::invalid_argument);
  EXPECT_THROW(BridgeCore({"b", false, {}, "1"}, {8, 0}), std::invalid_argument);
  EXPECT_THROW(BridgeCore({"b", false, {}, "1"}, {8, 8, std::chrono::seconds(0)}), std::invalid_argument);
}

TEST(BridgeCore, AnOversizedMessageGetsAnErrorStatusNamingBothSizesAndTheClientStays) {
  BridgeCore core({"b", false, {}, "1"}, {});
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto c = core.Connect("c", {});
  Drain(core, c);
  core.OnOversized(c, 2000000, 1048576);
  const auto frames = Drain(core, c);
  ASSERT_EQ(frames.size(), 1u);
  const json st = json::parse(frames[0].data);
  EXPECT_EQ(st["op"], "status");
  EXPECT_EQ(st["level"], 2);
  EXPECT_NE(st["message"].get<std::string>().find("2000000 bytes exceeds"), std::string::npos) << st.dump();
  EXPECT_NE(st["message"].get<std::string>().find("1048576"), std::string::npos) << st.dump();
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  core.Publish(a, 5, kPayload);
  EXPECT_EQ(Drain(core, c).size(), 1u);
  EXPECT_EQ(core.Stats()[0].oversized, 1u);
  EXPECT_EQ(core.Totals().malformed, 1u);
}

// A clock the test moves by hand.
struct ManualClock {
  std::chrono::steady_clock::time_point now{};
  BridgeLimits Limits(std::chrono::nanoseconds stall_timeout) {
    BridgeLimits l;
    l.max_queued_messages = 4;
    l.stall_timeout = stall_timeout;
    l.clock = [this] { return now; };
    return l;
  }
};

TEST(BridgeCore, AWriterThatOwesAPopForTheStallTimeoutIsReportedOnceAndCounted) {
  using std::chrono::seconds;
  ManualClock clock;
  BridgeCore core({"b", false, {}, "1"}, clock.Limits(seconds(3)));
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto stuck = core.Connect("stuck", {});
  const auto reader = core.Connect("reader", {});
  for (auto c : {stuck, reader}) {
    core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  }
  Drain(core, reader);
  ASSERT_TRUE(core.Pop(stuck).has_value());  // serverInfo handed to the writer at t = 0; its write never ends
  for (int t = 1; t <= 10; ++t) {
    clock.now += std::chrono::milliseconds(500);
    core.Publish(a, t, kPayload);
    ASSERT_EQ(Drain(core, reader).size(), 1u);  // the reader pops (and finds the queue empty) every time
    EXPECT_FALSE(core.CheckStalled(reader).has_value());
    const auto s = core.CheckStalled(stuck);
    if (t < 6) {
      EXPECT_FALSE(s.has_value()) << "at " << t * 0.5 << " s";
    } else if (t == 6) {
      ASSERT_TRUE(s.has_value()) << "at 3 s";
      EXPECT_TRUE(s->stalled);
      EXPECT_EQ(s->writer_waiting, seconds(3));
      EXPECT_EQ(s->dropped, 2u);  // 6 published into a queue of 4
    } else {
      EXPECT_FALSE(s.has_value()) << "reported twice";
    }
  }
  EXPECT_EQ(core.Totals().stalled, 1u);
  core.Disconnect(stuck);
  EXPECT_EQ(core.Totals().stalled, 1u);  // gone clients still counted
}

TEST(BridgeCore, AnIdleClientOrOneWokenJustNowIsNotStalledHoweverLongItWasQuiet) {
  ManualClock clock;
  BridgeCore core({"b", false, {}, "1"}, clock.Limits(std::chrono::seconds(3)));
  const uint32_t a = core.AddChannel(Cdr("/r/A"));
  const auto c = core.Connect("quiet", {});
  core.OnText(c, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", a}}}}}.dump());
  Drain(core, c);
  clock.now += std::chrono::hours(1);
  EXPECT_FALSE(core.CheckStalled(c).has_value());  // idle: nothing owed
  core.Publish(a, 1, kPayload);                    // wakes the writer now
  EXPECT_FALSE(core.CheckStalled(c).has_value());
  clock.now += std::chrono::milliseconds(2999);
  EXPECT_FALSE(core.CheckStalled(c).has_value());
  clock.now += std::chrono::milliseconds(1);
  EXPECT_TRUE(core.CheckStalled(c).has_value());
}

}  // namespace
}  // namespace rockex::foxglove
