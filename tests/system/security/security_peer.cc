// Test helper of the security system test: a participant that tries what an
// intruder (or a service of the wrong rig) would, with whatever identity
// --security / ROCKEX_IDENTITY give it (none: a plain participant).
//
//   security_peer --domain D --rig R command [--dx M] [--match-timeout-s S] [--command-id N]
//     writes one RELATIVE BucketCommand into rig/R once an arm driver's reader
//     matches (at the newest BucketState's stamp, as the intruder),
//     and waits for its completion. Prints "matched N", then "completed ID"
//     or "not completed"; a writer the permissions refuse: the error line on
//     stderr, exit 2.
//   security_peer --domain D --rig R state [--timeout-s S]
//     prints the first BucketState: "state X Z THETA LAST_COMPLETED MODE".
//   security_peer --domain D --rig R poses [--count N]
//     once a reader matches, writes RockPose frames 1..N (reliable, keep
//     all) and waits until every reader acknowledged them: "acked N".
//   security_peer --domain D --rig R publish-any
//     tries a writer of every rig topic in rig/R and of every model topic:
//     "refused TOPIC" / "allowed TOPIC" per topic.
#include <cstdio>
#include <iostream>
#include <optional>

#include "dds/endpoint.h"
#include "dds/error.h"
#include "dds/types.h"
#include "util/cli.h"
#include "util/logging.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

std::optional<dds::Owned<rockex_BucketState>> NextState(dds::Reader<rockex_BucketState>& r,
                                                        std::chrono::nanoseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until) {
    r.WaitForData(std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now()));
    std::optional<dds::Owned<rockex_BucketState>> last;
    for (auto& s : r.Take()) {
      if (s.valid()) last = std::move(s.sample);
    }
    if (last) return last;
  }
  return std::nullopt;
}

int Command(const dds::Participant& p, const std::string& rig, double dx, double match_s, uint64_t id) {
  const std::string part = dds::RigPartition(rig);
  dds::Writer<rockex_BucketCommand> commands(p, part, dds::profile::Command());
  const bool matched = commands.WaitForReaders(1, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                      std::chrono::duration<double>(match_s)));
  std::printf("matched %u\n", commands.MatchedReaders());
  std::fflush(stdout);
  if (!matched) return 0;
  dds::Reader<rockex_BucketState> states(p, part, dds::profile::Sensor(64));
  const auto state = NextState(states, 10s);
  rockex_BucketCommand c{};
  c.command_id = id;
  c.kind = rockex_COMMAND_RELATIVE;
  c.dx_m = dx;
  c.duration_s = 1.0;
  c.issued_ns = state ? (*state)->stamp_ns : 0;
  std::snprintf(c.source, sizeof c.source, "intruder");
  commands.Write(c);
  const auto until = Clock::now() + 15s;
  while (Clock::now() < until) {
    const auto s = NextState(states, 1s);
    if (s && (*s)->last_completed_command_id == c.command_id) {
      std::printf("completed %llu\n", static_cast<unsigned long long>(c.command_id));
      return 0;
    }
  }
  std::printf("not completed\n");
  return 0;
}

int State(const dds::Participant& p, const std::string& rig, double timeout_s) {
  dds::Reader<rockex_BucketState> states(p, dds::RigPartition(rig), dds::profile::Sensor(64));
  const auto s = NextState(states, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                       std::chrono::duration<double>(timeout_s)));
  if (!s) {
    std::printf("no state\n");
    return 1;
  }
  std::printf("state %.6f %.6f %.6f %llu %d\n", (*s)->x_m, (*s)->z_m, (*s)->theta_rad,
              static_cast<unsigned long long>((*s)->last_completed_command_id), static_cast<int>((*s)->mode));
  return 0;
}

int Poses(const dds::Participant& p, const std::string& rig, int count) {
  dds::Qos q = dds::profile::Sensor();
  q.KeepAll().Reliable(DDS_SECS(10));
  dds::Writer<rockex_RockPose> poses(p, dds::RigPartition(rig), q);
  if (!poses.WaitForReaders(1, 20s)) {
    std::printf("no reader\n");
    return 1;
  }
  for (int i = 1; i <= count; ++i) {
    rockex_RockPose s{};
    s.body_id = 1;
    s.frame_number = static_cast<uint64_t>(i);
    s.stamp_ns = static_cast<int64_t>(i) * 8'333'333;
    s.x_m = 0.5;
    s.tracking_valid = true;
    poses.Write(s);
  }
  if (dds_wait_for_acks(poses.get(), DDS_SECS(20)) != DDS_RETCODE_OK) {
    std::printf("not acked\n");
    return 1;
  }
  std::printf("acked %d\n", count);
  return 0;
}

template <class T>
void TryWriter(const dds::Participant& p, const std::string& partition) {
  try {
    dds::Writer<T> w(p, partition, dds::profile::Command());
    std::printf("allowed %s\n", dds::TopicTraits<T>::kTopic);
  } catch (const dds::SecurityError& e) {
    std::printf("refused %s\n", dds::TopicTraits<T>::kTopic);
  }
}

int PublishAny(const dds::Participant& p, const std::string& rig) {
  const std::string part = dds::RigPartition(rig);
  TryWriter<rockex_RockPose>(p, part);
  TryWriter<rockex_BucketState>(p, part);
  TryWriter<rockex_BucketCommand>(p, part);
  TryWriter<rockex_ArmSetpoint>(p, part);
  TryWriter<rockex_ArmFeedback>(p, part);
  TryWriter<rockex_GroundTruth>(p, part);
  TryWriter<rockex_EpisodeEvent>(p, part);
  TryWriter<rockex_RockEstimate>(p, part);
  TryWriter<rockex_ControllerState>(p, part);
  TryWriter<rockex_SimResetRequest>(p, part);
  TryWriter<rockex_SimResetReply>(p, part);
  TryWriter<rockex_ModelStatus>(p, dds::kModelPartition);
  TryWriter<rockex_PredictRequest>(p, dds::kModelPartition);
  TryWriter<rockex_PredictReply>(p, dds::kModelPartition);
  TryWriter<rockex_ModelReloadRequest>(p, dds::kModelPartition);
  TryWriter<rockex_ModelReloadReply>(p, dds::kModelPartition);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"DDS Security test peer", "security_peer"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  std::string mode;
  double dx = 0.03, match_s = 5, timeout_s = 10;
  int count = 500;
  uint64_t command_id = 900001;
  app.add_option("mode", mode)->required()->check(CLI::IsMember({"command", "state", "poses", "publish-any"}));
  app.add_option("--count", count);
  app.add_option("--dx", dx);
  app.add_option("--command-id", command_id);
  app.add_option("--match-timeout-s", match_s);
  app.add_option("--timeout-s", timeout_s);
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("security_peer", common.rig, common.log_level);
  try {
    dds::Participant p(common.domain, common.dds_config);
    if (mode == "command") return Command(p, common.rig, dx, match_s, command_id);
    if (mode == "state") return State(p, common.rig, timeout_s);
    if (mode == "poses") return Poses(p, common.rig, count);
    return PublishAny(p, common.rig);
  } catch (const std::exception& e) {
    std::cerr << "security_peer: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
