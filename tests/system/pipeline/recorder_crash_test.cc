// Crash test: rockex-recorder records a publisher process's RockPose stream;
// it is SIGKILLed mid-episode (during a pause after the publisher's burst
// was acknowledged by the recorder's reliable reader); Recover() of the open
// file holds every message the publisher had sent before the kill, in
// order, with contiguous channel sequence numbers.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <set>

#include "dds/raw.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "process.h"
#include "recording/mcap_reader.h"
#include "recording/mcap_recover.h"
#include "recording/mcap_validate.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

TEST(RecorderCrash, SigkillMidEpisodeLosesNothingAcknowledged) {
  const int domain = test::TestDomain();
  const fs::path dir = fs::temp_directory_path() / ("recorder_crash_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string rig = "crash" + std::to_string(::getpid());
  test::Process recorder({test::BinPath("rockex-recorder"), "--domain", std::to_string(domain), "--rig", rig, "--out",
                          dir.string(), "--log-level", "warn"});
  ASSERT_TRUE(recorder.WaitFor("recording", 20s));
  test::Process publisher({test::TestBinPath("pipeline_pose_publisher"), "--domain", std::to_string(domain), "--rig",
                           rig, "--bursts", "1000", "--burst", "250", "--pause-ms", "400", "--log-level", "warn"});
  ASSERT_TRUE(publisher.WaitFor("begin", 30s));
  // Let a few bursts through, then kill right after an acknowledged one.
  uint64_t acked = 0;
  for (int i = 0; i < 4; ++i) {
    auto line = publisher.WaitFor("acked", 30s);
    ASSERT_TRUE(line);
    acked = std::stoull(line->substr(6));
  }
  std::this_thread::sleep_for(150ms);  // inside the 400 ms pause: the recorder has taken the burst
  recorder.Signal(SIGKILL);
  ASSERT_EQ(recorder.Wait(10s), 128 + SIGKILL);
  publisher.Signal(SIGTERM);
  publisher.Wait(10s);

  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  const fs::path open_file = files.back();  // the episode 1 file
  EXPECT_NE(open_file.filename().string().find("_ep0001"), std::string::npos) << open_file;
  EXPECT_FALSE(recording::Validate(open_file.string()).ok()) << "a killed writer leaves no summary";
  const std::string recovered = (dir / "recovered.mcap.tmp").string();
  const recording::RecoveryReport rep = recording::Recover(open_file.string(), recovered);
  EXPECT_FALSE(rep.input_complete);
  EXPECT_TRUE(recording::Validate(recovered).ok());

  recording::McapReader reader(recovered);
  const recording::Channel* ch = reader.FindChannel("/" + rig + "/RockPose");
  ASSERT_NE(ch, nullptr);
  recording::ReadOptions ro;
  ro.topics = {ch->topic};
  std::vector<uint64_t> frames;
  std::vector<uint32_t> seqs;
  reader.ForEachMessage(ro, [&](const recording::MessageView& m) {
    dds::Owned<rockex_RockPose> p;
    std::string why;
    ASSERT_TRUE(dds::DecodeCdr(m.data, p, &why)) << why;
    frames.push_back(p->frame_number);
    seqs.push_back(m.sequence);
  });
  ASSERT_GE(frames.size(), acked) << "messages acknowledged before the kill are missing";
  for (uint64_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i], i + 1) << "gap or reorder at " << i;
    ASSERT_EQ(seqs[i], i + 1);
  }
  const recording::Channel* ev = reader.FindChannel("/" + rig + "/EpisodeEvent");
  ASSERT_NE(ev, nullptr);
  EXPECT_EQ(reader.statistics().channel_message_counts.at(ev->id), 1u);  // the BEGIN
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
