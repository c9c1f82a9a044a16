// Test helper for the recorder crash test and benchmark: publishes RockPose
// samples (frame_number = 1, 2, ...) on rig/<rig> in bursts, waits until
// every matched reader acknowledged each burst (dds_wait_for_acks), then
// prints "acked <total>" and pauses. Before the first burst it waits for
// --readers matched readers and publishes EpisodeEvent BEGIN --episode.
//
// usage: pipeline_pose_publisher --domain D --rig R --bursts N --burst B [--pause-ms P] [--readers 1]
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "util/cli.h"

int main(int argc, char** argv) {
  using namespace rockex;
  CLI::App app{"RockPose burst publisher (tests)", "pipeline_pose_publisher"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  int bursts = 10, burst = 100, pause_ms = 200, readers = 1;
  uint32_t episode = 1;
  app.add_option("--bursts", bursts);
  app.add_option("--burst", burst);
  app.add_option("--pause-ms", pause_ms);
  app.add_option("--readers", readers);
  app.add_option("--episode", episode);
  if (auto code = util::Parse(app, argc, argv)) return *code;
  dds::Participant p(common.domain, common.dds_config);
  const std::string partition = dds::RigPartition(common.rig);
  dds::Qos q = dds::profile::Sensor();
  q.KeepAll().Reliable(DDS_SECS(10));
  dds::Writer<rockex_RockPose> poses(p, partition, q);
  dds::Writer<rockex_EpisodeEvent> events(p, partition, dds::profile::Status(8));
  if (!poses.WaitForReaders(static_cast<uint32_t>(readers), std::chrono::seconds(20)) ||
      !events.WaitForReaders(static_cast<uint32_t>(readers), std::chrono::seconds(20))) {
    std::fprintf(stderr, "no readers matched\n");
    return 1;
  }
  rockex_EpisodeEvent ev{};
  ev.episode = episode;
  ev.kind = rockex_EPISODE_BEGIN;
  events.Write(ev);
  dds_wait_for_acks(events.get(), DDS_SECS(10));
  std::printf("begin %u\n", episode);
  std::fflush(stdout);
  uint64_t n = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int b = 0; b < bursts; ++b) {
    for (int i = 0; i < burst; ++i) {
      rockex_RockPose s{};
      s.body_id = 1;
      s.frame_number = ++n;
      s.stamp_ns = static_cast<int64_t>(n) * 8'333'333;
      s.x_m = 0.5 + 1e-6 * static_cast<double>(n);
      s.z_m = 0.1;
      s.theta_rad = 0.01;
      s.mean_error_m = 1e-4;
      s.tracking_valid = true;
      poses.Write(s);
    }
    if (dds_wait_for_acks(poses.get(), DDS_SECS(30)) != DDS_RETCODE_OK) {
      std::fprintf(stderr, "acks timed out\n");
      return 1;
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("acked %llu %.6f\n", static_cast<unsigned long long>(n), s);
    std::fflush(stdout);
    if (pause_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(pause_ms));
  }
  std::printf("done %llu\n", static_cast<unsigned long long>(n));
  std::fflush(stdout);
  return 0;
}
