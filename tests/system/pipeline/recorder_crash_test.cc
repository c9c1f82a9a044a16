// Crash test: rockex-recorder records a publisher process's RockPose stream;
// it is SIGKILLed mid-episode, once the open file holds every message the
// recorder's reliable reader had acknowledged; Recover() of the killed file
// holds every one of them, in order, with contiguous channel sequence
// numbers.
//
// A DDS acknowledgement means "in the reader's history cache", not "in the
// file": the recorder's reader thread, queue and writer thread come after
// it. So the kill waits for the recorder's own word that the acknowledged
// messages are in the file (--report-written: "written <n> RockPose=<n>"
// once its writer thread has written them through; the test fails if that
// never comes) instead of sleeping a fixed time, which lost 55 of 1000
// under a loaded CI run. The acknowledgement-to-file latency is printed.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <algorithm>
#include <cstdio>
#include <stdexcept>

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

// RockPose frame numbers and channel sequences in `recovered`, a complete
// (recovered) recording.
struct PoseRecord {
  std::vector<uint64_t> frames;
  std::vector<uint32_t> seqs;
  uint64_t episode_events = 0;
};

PoseRecord ReadPoses(const fs::path& recovered, const std::string& rig) {
  PoseRecord out;
  recording::McapReader reader(recovered.string());
  const recording::Channel* ch = reader.FindChannel("/" + rig + "/RockPose");
  if (ch == nullptr) return out;
  recording::ReadOptions ro;
  ro.topics = {ch->topic};
  reader.ForEachMessage(ro, [&](const recording::MessageView& m) {
    dds::Owned<rockex_RockPose> p;
    std::string why;
    if (!dds::DecodeCdr(m.data, p, &why)) throw std::runtime_error("undecodable RockPose: " + why);
    out.frames.push_back(p->frame_number);
    out.seqs.push_back(m.sequence);
  });
  if (const recording::Channel* ev = reader.FindChannel("/" + rig + "/EpisodeEvent")) {
    out.episode_events = reader.statistics().channel_message_counts.at(ev->id);
  }
  return out;
}

fs::path NewestFile(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".mcap") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files.empty() ? fs::path{} : files.back();
}

TEST(RecorderCrash, SigkillMidEpisodeLosesNothingAcknowledged) {
  const int domain = test::TestDomain();
  const fs::path dir = fs::temp_directory_path() / ("recorder_crash_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string rig = "crash" + std::to_string(::getpid());
  test::Process recorder({test::BinPath("rockex-recorder"), "--domain", std::to_string(domain), "--rig", rig, "--out",
                          dir.string(), "--log-level", "warn", "--report-written"});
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
  const auto acked_at = std::chrono::steady_clock::now();
  // Kill once the recorder says the file holds every acknowledged message.
  uint64_t in_file = 0;
  const auto deadline = acked_at + 20s;
  while (in_file < acked) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left <= 0ms) break;
    const auto line = recorder.WaitFor("written ", left);
    if (!line) break;
    const auto at = line->find(" RockPose=");
    if (at != std::string::npos) in_file = std::stoull(line->substr(at + 10));
  }
  const fs::path open_file = NewestFile(dir);
  const double latency_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - acked_at).count();
  std::printf("acknowledged %llu, in the file after %.1f ms (%llu messages)\n", static_cast<unsigned long long>(acked),
              latency_ms, static_cast<unsigned long long>(in_file));
  ASSERT_GE(in_file, acked) << "acknowledged messages did not reach the file within 20 s";
  recorder.Signal(SIGKILL);
  ASSERT_EQ(recorder.Wait(10s), 128 + SIGKILL);
  publisher.Signal(SIGTERM);
  publisher.Wait(10s);

  ASSERT_EQ(NewestFile(dir), open_file) << "no file begun after the one probed";
  EXPECT_NE(open_file.filename().string().find("_ep0001"), std::string::npos) << open_file;
  EXPECT_FALSE(recording::Validate(open_file.string()).ok()) << "a killed writer leaves no summary";
  const fs::path recovered = dir / "recovered.mcap.tmp";
  const recording::RecoveryReport rep = recording::Recover(open_file.string(), recovered.string());
  EXPECT_FALSE(rep.input_complete);
  EXPECT_TRUE(recording::Validate(recovered.string()).ok());

  const PoseRecord poses = ReadPoses(recovered, rig);
  ASSERT_GE(poses.frames.size(), acked) << "messages acknowledged before the kill are missing";
  ASSERT_GE(poses.frames.size(), in_file) << "messages in the file before the kill are missing after it";
  for (uint64_t i = 0; i < poses.frames.size(); ++i) {
    ASSERT_EQ(poses.frames[i], i + 1) << "gap or reorder at " << i;
    ASSERT_EQ(poses.seqs[i], i + 1);
  }
  EXPECT_EQ(poses.episode_events, 1u);  // the BEGIN
  fs::remove_all(dir);
}

}  // namespace
}  // namespace rockex
