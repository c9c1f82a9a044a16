// The DDS layer across real processes on loopback: every type round-trips
// field for field, rig partitions isolate, rpc never misroutes, loses or
// duplicates a reply, a dead server times out, a client waits for its server,
// and bad flags/configs give one-line errors with exit code 2.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "patterns.h"
#include "process.h"

namespace rockex::test {
namespace {
using namespace std::chrono_literals;
using nlohmann::json;

std::vector<std::string> Peer(std::vector<std::string> args) {
  std::vector<std::string> argv{TestBinPath("rockex-dds-peer"), "--domain", std::to_string(TestDomain())};
  argv.insert(argv.end(), args.begin(), args.end());
  return argv;
}

std::map<std::string, json> ReceivedByTopic(Process& sub, int expect) {
  std::map<std::string, json> got;
  for (int i = 0; i < expect; ++i) {
    auto line = sub.ReadLine(20s);
    if (!line || line->rfind("done", 0) == 0) break;
    auto j = json::parse(*line);
    got[j["topic"]] = j["sample"];
  }
  return got;
}

TEST(DdsIntegration, EveryTypeRoundTripsFieldForField) {
  Process sub(Peer({"subscribe", "--partition", "rig/a", "--expect", "18", "--timeout-ms", "20000"}));
  ASSERT_TRUE(sub.WaitFor("subscribed", 10s));
  Process pub(Peer({"publish", "--partition", "rig/a", "--k", "3", "--readers", "1"}));
  auto got = ReceivedByTopic(sub, 18);
  ASSERT_EQ(got.size(), AllTypes().size());
  for (const auto& c : AllTypes()) {
    ASSERT_TRUE(got.count(c.topic)) << c.topic;
    EXPECT_EQ(got[c.topic], c.expected(3)) << c.topic;
  }
  EXPECT_EQ(pub.Wait(20s), 0);
}

TEST(DdsIntegration, RigPartitionsIsolate) {
  Process sub_a(Peer({"subscribe", "--partition", "rig/a", "--timeout-ms", "6000"}));
  Process sub_b(Peer({"subscribe", "--partition", "rig/b", "--timeout-ms", "6000"}));
  ASSERT_TRUE(sub_a.WaitFor("subscribed", 10s));
  ASSERT_TRUE(sub_b.WaitFor("subscribed", 10s));
  Process pub_a(Peer({"publish", "--partition", "rig/a", "--k", "7", "--readers", "1"}));
  Process pub_b(Peer({"publish", "--partition", "rig/b", "--k", "5", "--readers", "1"}));
  EXPECT_EQ(pub_a.Wait(20s), 0);
  EXPECT_EQ(pub_b.Wait(20s), 0);
  auto check = [](Process& sub, int k_own, int k_other) {
    int own = 0;
    for (const auto& line : sub.ReadAll(15s)) {
      if (line.rfind("{", 0) != 0) continue;
      auto j = json::parse(line);
      const TypeCase* c = nullptr;
      for (const auto& t : AllTypes()) {
        if (t.topic == j["topic"]) c = &t;
      }
      ASSERT_NE(c, nullptr);
      EXPECT_NE(j["sample"], c->expected(k_other)) << "a sample crossed partitions on " << c->topic;
      EXPECT_EQ(j["sample"], c->expected(k_own)) << c->topic;
      ++own;
    }
    EXPECT_EQ(own, static_cast<int>(AllTypes().size()));
  };
  check(sub_a, 7, 5);
  check(sub_b, 5, 7);
}

TEST(DdsIntegration, RpcTwoServersThreeClientsNeverMisroute) {
  Process s1(Peer({"echo-server", "--partition", "rig/rpc", "--id", "s1"}));
  Process s2(Peer({"echo-server", "--partition", "rig/rpc", "--id", "s2"}));
  ASSERT_TRUE(s1.WaitFor("serving", 10s));
  ASSERT_TRUE(s2.WaitFor("serving", 10s));
  std::vector<std::unique_ptr<Process>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<Process>(Peer({"rpc-client", "--partition", "rig/rpc", "--calls", "10000",
                                                       "--window", "32", "--targets", "s1,s2", "--timeout-ms",
                                                       "5000"})));
  }
  for (auto& c : clients) {
    auto line = c->ReadLine(180s);
    ASSERT_TRUE(line.has_value());
    auto j = json::parse(*line);
    SCOPED_TRACE(*line);
    EXPECT_EQ(j["ok"], 10000);
    EXPECT_EQ(j["misrouted"], 0);
    EXPECT_EQ(j["lost"], 0);
    EXPECT_EQ(j["duplicates"], 0);
    EXPECT_EQ(j["foreign"], 0);
    EXPECT_EQ(j["server_errors"], 0);
    EXPECT_EQ(j["per_server"]["s1"], 5000);
    EXPECT_EQ(j["per_server"]["s2"], 5000);
    EXPECT_EQ(c->Wait(10s), 0);
  }
}

TEST(DdsIntegration, CallToDeadServerTimesOutWithinTimeout) {
  const std::string go = (std::filesystem::temp_directory_path() / ("rockex-go-" + std::to_string(getpid()))).string();
  std::filesystem::remove(go);
  Process server(Peer({"echo-server", "--partition", "rig/dead", "--id", "doomed"}));
  ASSERT_TRUE(server.WaitFor("serving", 10s));
  Process client(Peer({"call-after", "--partition", "rig/dead", "--go-file", go, "--timeout-ms", "400"}));
  ASSERT_TRUE(client.WaitFor("matched doomed", 20s));
  server.Signal(SIGKILL);
  server.Wait(5s);
  std::ofstream(go) << "go";
  auto line = client.ReadLine(10s);
  std::filesystem::remove(go);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  EXPECT_EQ(j["status"], "timeout");
  EXPECT_GE(j["call_ms"].get<double>(), 400.0);
  EXPECT_LT(j["call_ms"].get<double>(), 400.0 + 250.0);
}

TEST(DdsIntegration, ClientStartedBeforeServerWaitsAndKeepsFirstCall) {
  Process client(Peer({"call-after", "--partition", "rig/late", "--timeout-ms", "3000", "--wait-server-ms", "20000"}));
  // The server starts only once the client is up and waiting for one.
  ASSERT_TRUE(client.WaitFor("waiting for a server", 20s));
  Process server(Peer({"echo-server", "--partition", "rig/late", "--id", "late"}));
  ASSERT_TRUE(client.WaitFor("matched late", 25s));
  auto line = client.ReadLine(10s);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["value"], 4242);
  // That it waited is the order above: the server was started only after
  // the client said it was waiting (no fixed delay to measure against).
}

// Exit code and stderr line count of a rockex command.
std::pair<int, std::vector<std::string>> RunRockex(std::vector<std::string> args) {
  const std::string err = (std::filesystem::temp_directory_path() / ("rockex-err-" + std::to_string(getpid()))).string();
  std::filesystem::remove(err);
  std::vector<std::string> argv{BinPath("rockex")};
  argv.insert(argv.end(), args.begin(), args.end());
  Process p(argv, {}, err);
  p.ReadAll(20s);
  const int code = p.Wait(20s).value_or(-1);
  std::vector<std::string> lines;
  std::ifstream in(err);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  std::filesystem::remove(err);
  return {code, lines};
}

TEST(DdsIntegration, BadFlagsAndConfigsGiveOneLineErrorAndExitCode2) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"echo", "RockPose", "--no-such-flag"},
           {"echo"},  // missing required topic
           {"echo", "NoSuchTopic"},
           {"topics", "--domain", "999"},
           {"echo", "RockPose", "--count", "1", "--dds-config", "<CycloneDDS><Domain><Bogus/></Domain></CycloneDDS>"},
           {"topics", "--dds-config", "/no/such/file.xml"},
       }) {
    auto [code, lines] = RunRockex(args);
    std::string joined;
    for (auto& a : args) joined += a + " ";
    EXPECT_EQ(code, 2) << joined;
    EXPECT_EQ(lines.size(), 1u) << joined << (lines.empty() ? "" : ": " + lines.front());
  }
}

TEST(DdsIntegration, EchoToolPrintsEveryField) {
  Process echo({BinPath("rockex"), "echo", "BucketState", "--rig", "cli", "--count", "1", "--domain",
                std::to_string(TestDomain())});
  // The publisher writes once the echo's reader has matched (--readers 1).
  Process pub(Peer({"publish", "--partition", "rig/cli", "--k", "2", "--readers", "1"}));
  auto line = echo.ReadLine(20s);
  ASSERT_TRUE(line.has_value());
  const TypeCase* bs = nullptr;
  for (const auto& t : AllTypes()) {
    if (t.topic == "BucketState") bs = &t;
  }
  ASSERT_NE(bs, nullptr);
  EXPECT_EQ(json::parse(*line), bs->expected(2));
  EXPECT_EQ(echo.Wait(10s), 0);
}

}  // namespace
}  // namespace rockex::test
