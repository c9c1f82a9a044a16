// System test of `rockex echo` (issue 17): with no QoS flag it gets a sample
// of every topic that a small-pit `rockex collect --spawn-rig` run and a
// model server write (volatile sensor and command streams, transient-local
// status, rpc requests and replies), each echo started before the traffic;
// and a writer whose QoS cannot match is named on stderr with the policy.
// RockEstimate and ControllerState need the estimator and optimizer, and
// rq/rr Predict and ModelReload a model client: not covered here.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include <nlohmann/json.hpp>

#include "dds/catalog.h"
#include "dds/error.h"
#include "dds/endpoint.h"
#include "dds/raw.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "process.h"
#include "rig/dataset.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Process;

std::string ReadText(const fs::path& path) {
  std::ifstream f(path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// 40 rows of smooth synthetic rock motion: enough for a model the server loads.
void WriteTinyDataset(const fs::path& path) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  std::ofstream f(path);
  f << rig::DatasetHeader(false) << "\n";
  f.precision(17);
  for (int i = 0; i < 40; ++i) {
    const double xi[8] = {0.1 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 0.2 * u(rng), 0.1 + 0.05 * u(rng),
                          1.5 * u(rng), 0.01 + 0.01 * u(rng), 0.05 * u(rng)};
    for (double v : xi) f << v << ",";
    f << 0.5 * xi[6] * std::cos(xi[5]) << "," << 0.3 * xi[6] * std::sin(xi[5]) << "," << 0.2 * xi[7] << "\n";
  }
}

// The QoS every rockex writer of a topic with this profile uses.
dds::Qos WriterQos(dds::WriterProfile w) {
  switch (w) {
    case dds::WriterProfile::kSensor: return dds::profile::Sensor();
    case dds::WriterProfile::kCommand: return dds::profile::Command();
    case dds::WriterProfile::kStatus: return dds::profile::Status();
    case dds::WriterProfile::kRpcRequest: return dds::profile::RpcRequest();
    case dds::WriterProfile::kRpcReply: return dds::profile::RpcReply();
  }
  return dds::profile::Sensor();
}

class EchoSystem : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("echo_system_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::unique_ptr<Process> Echo(const std::string& topic, const std::string& timeout_s) {
    // As the README writes it: `rockex echo TOPIC --rig R`, no QoS flag.
    return std::make_unique<Process>(
        std::vector<std::string>{rockex_, "--domain", domain_, "echo", topic, "--rig", rig_, "--count", "1",
                                 "--timeout", timeout_s},
        std::vector<std::string>{}, (dir_ / (Safe(topic) + ".err")).string());
  }
  static std::string Safe(std::string s) {
    for (char& c : s) {
      if (c == '/') c = '_';
    }
    return s;
  }

  fs::path dir_;
  const std::string rockex_ = test::BinPath("rockex");
  const std::string domain_ = std::to_string(test::TestDomain());
  const std::string rig_ = "echo" + std::to_string(::getpid());
};

TEST_F(EchoSystem, EveryTopicOfACollectRunAndAModelServerGivesASample) {
  // A model server with a tiny model: ModelStatus (transient-local, partition model).
  WriteTinyDataset(dir_ / "d.csv");
  {
    Process train({rockex_, "train", "--data", (dir_ / "d.csv").string(), "--out", (dir_ / "m.pb").string(),
                   "--restarts", "1"},
                  {}, (dir_ / "train.err").string());
    train.ReadAll(120s);
    ASSERT_EQ(train.Wait(10s), 0) << ReadText(dir_ / "train.err");
  }
  Process server({test::BinPath("rockex-model_server"), "--domain", domain_, "--model", (dir_ / "m.pb").string(),
                  "--server-id", rig_},
                 {}, (dir_ / "server.err").string());

  const std::vector<std::string> topics{"RockPose",     "BucketState",  "BucketCommand", "ArmSetpoint",
                                        "ArmFeedback",  "GroundTruth",  "EpisodeEvent",  "rq/SimReset",
                                        "rr/SimReset",  "ModelStatus"};
  std::map<std::string, std::unique_ptr<Process>> echoes;
  for (const auto& t : topics) echoes[t] = Echo(t, "30");
  // The echo readers exist before the rig writes: each matches a writer
  // with its topic's production QoS (which then goes, having written nothing).
  // Not ModelStatus: its server already runs, so that echo may have its
  // sample and be gone.
  {
    dds::Participant p(test::TestDomain());
    for (const auto& t : topics) {
      const dds::TopicEntry* e = dds::FindTopic(t);
      ASSERT_NE(e, nullptr) << t;
      if (e->model_partition) continue;
      dds::RawWriter probe(p, e->descriptor, e->topic, e->model_partition ? dds::kModelPartition : dds::RigPartition(rig_),
                           WriterQos(e->writer_profile));
      ASSERT_TRUE(dds::detail::WaitForMatches(probe.get(), true, 1, 30s)) << "no echo reader of " << t;
    }
  }

  Process collect({rockex_, "--domain", domain_, "--rig", rig_, "--log-level", "warn", "collect", "--spawn-rig",
                   "--sim-small", "--episodes", "1", "--steps", "3", "--out", (dir_ / "rec").string()},
                  {}, (dir_ / "collect.err").string());
  const auto collect_out = collect.ReadAll(120s);
  ASSERT_EQ(collect.Wait(30s), 0) << ReadText(dir_ / "collect.err");

  for (const auto& t : topics) {
    Process& echo = *echoes[t];
    const auto lines = echo.ReadAll(40s);
    const auto rc = echo.Wait(10s);
    const std::string err = ReadText(dir_ / (Safe(t) + ".err"));
    EXPECT_EQ(rc, 0) << t << ": " << err;
    ASSERT_EQ(lines.size(), 1u) << t << ": " << err;
    const auto j = nlohmann::json::parse(lines[0], nullptr, false);
    EXPECT_TRUE(j.is_object()) << t << ": " << lines[0];
    EXPECT_EQ(err.find("does not match"), std::string::npos) << t << ": " << err;
  }
  server.Signal(SIGTERM);
  EXPECT_EQ(server.Wait(10s), 0) << ReadText(dir_ / "server.err");
}

// A volatile writer on a status topic (echo asks for transient-local there):
// echo says which policy is incompatible, once, and exits 1 without a sample;
// `rockex topics` meanwhile names the pair that cannot match.
TEST_F(EchoSystem, AWriterThatCannotMatchIsNamedWithThePolicy) {
  dds::Participant p(test::TestDomain());
  dds::Writer<rockex_EpisodeEvent> writer(p, dds::RigPartition(rig_), dds::profile::Sensor());
  auto echo = Echo("EpisodeEvent", "6");
  // Echo's reader exists once our writer sees it and cannot match it.
  dds::Check(dds_set_status_mask(writer.get(), DDS_OFFERED_INCOMPATIBLE_QOS_STATUS), "status mask");
  {
    dds::WaitSet ws(p);
    ws.Attach(writer.get(), 1);
    const auto until = std::chrono::steady_clock::now() + 30s;
    dds_offered_incompatible_qos_status_t st{};
    while (dds_get_offered_incompatible_qos_status(writer.get(), &st) == DDS_RETCODE_OK && st.total_count == 0 &&
           std::chrono::steady_clock::now() < until) {
      ws.Wait(until - std::chrono::steady_clock::now());
    }
    ASSERT_GT(st.total_count, 0u) << "echo's reader never appeared";
  }
  Process topics({rockex_, "--domain", domain_, "topics", "--wait", "2"}, {}, (dir_ / "topics.err").string());
  const auto listing = topics.ReadAll(20s);
  EXPECT_EQ(topics.Wait(10s), 0) << ReadText(dir_ / "topics.err");
  std::string all;
  for (const auto& l : listing) all += l + "\n";
  EXPECT_NE(all.find("qos mismatch: EpisodeEvent in 'rig/" + rig_ +
                     "': a reader asks for transient-local DURABILITY, a writer offers volatile (1 pair that never "
                     "matches)\n"),
            std::string::npos)
      << all;

  const auto lines = echo->ReadAll(20s);
  EXPECT_EQ(echo->Wait(10s), 1);
  EXPECT_TRUE(lines.empty());
  const std::string err = ReadText(dir_ / "EpisodeEvent.err");
  const std::string expected = "a writer of 'EpisodeEvent' in partition 'rig/" + rig_ + "' on domain " + domain_ +
                               " does not match this reader (reliable, transient-local): incompatible DURABILITY QoS\n";
  EXPECT_NE(err.find(expected), std::string::npos) << err;
  EXPECT_EQ(err.find(expected), err.rfind(expected)) << "reported twice: " << err;
  EXPECT_EQ(writer.MatchedReaders(), 0u);
}

}  // namespace
}  // namespace rockex
