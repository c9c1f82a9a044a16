// rockex-cli-requires: rockex_pipeline rockex_recording rockex_dds
// `rockex replay FILE [--rate 1.0 | --as-fast-as-possible] [--rig R] [--topics a,b]`:
// republishes a recording's CDR samples on DDS (RawWriter, the rig's QoS
// per topic) with their original timing (log-time deltas divided by the
// rate) or as fast as possible, so the estimator or controller can be re-run
// on recorded data. The target rig defaults to --rig; channels are mapped by
// their dds_topic metadata.
#include <chrono>
#include <iostream>
#include <map>
#include <memory>
#include <thread>

#include "cli/command.h"
#include "dds/catalog.h"
#include "dds/raw.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "recording/mcap_reader.h"

namespace {
using namespace rockex;

struct ReplayOptions {
  std::string file;
  double rate = 1.0;
  bool afap = false;
  std::vector<std::string> topics;
  double wait_readers_s = 2.0;
};

// The writer QoS the rig's own writers of this topic use (the catalogue's profile).
dds::Qos QosFor(const dds::TopicEntry& entry) {
  switch (entry.writer_profile) {
    case dds::WriterProfile::kStatus: return dds::profile::Status(8);
    case dds::WriterProfile::kCommand: return dds::profile::Command();
    case dds::WriterProfile::kRpcRequest: return dds::profile::RpcRequest();
    case dds::WriterProfile::kRpcReply: return dds::profile::RpcReply();
    case dds::WriterProfile::kSensor: break;
  }
  return dds::profile::Sensor(256);
}

int RunReplay(const ReplayOptions& o, const util::CommonOptions& common) {
  if (!o.afap && !(o.rate > 0.0)) {
    std::cerr << "rockex replay: error: --rate must be > 0\n";
    return util::kUsageError;
  }
  recording::McapReader reader(o.file);
  dds::Shutdown::Install();
  dds::Participant p(common.domain, common.dds_config);
  const std::string partition = dds::RigPartition(common.rig);
  std::map<uint16_t, std::unique_ptr<dds::RawWriter>> writers;
  std::vector<std::string> selected;
  for (const auto& [id, ch] : reader.channels()) {
    auto it = ch.metadata.find("dds_topic");
    const std::string topic = it != ch.metadata.end() ? it->second : ch.topic;
    if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), topic) == o.topics.end()) continue;
    const dds::TopicEntry* e = dds::FindTopic(topic);
    if (e == nullptr || e->model_partition || ch.message_encoding != "cdr") {
      std::cerr << "rockex replay: skipping channel " << ch.topic << " (not a rig topic in cdr)\n";
      continue;
    }
    writers[id] = std::make_unique<dds::RawWriter>(p, e->descriptor, e->topic, partition, QosFor(*e));
    selected.push_back(topic);
  }
  for (const auto& t : o.topics) {
    if (std::find(selected.begin(), selected.end(), t) == selected.end()) {
      std::cerr << "rockex replay: error: topic '" << t << "' is not in " << o.file << "\n";
      return util::kUsageError;
    }
  }
  // Give readers a moment to match so the first samples are not lost: every
  // reader, not only the first (a recorder and an estimator both read
  // RockPose; the writer that stopped waiting at the estimator's match lost
  // the recorder the first samples). Each writer waits for a match, then
  // until its matched count has not changed for 0.5 s (discovery settled),
  // all within --wait-readers-s.
  const auto match_deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_readers_s);
  for (auto& [id, w] : writers) {
    uint32_t count = 0;
    auto changed = std::chrono::steady_clock::now();
    while (std::chrono::steady_clock::now() < match_deadline) {
      dds_publication_matched_status_t st{};
      if (dds_get_publication_matched_status(w->get(), &st) == DDS_RETCODE_OK && st.current_count != count) {
        count = st.current_count;
        changed = std::chrono::steady_clock::now();
      }
      if (count > 0 && std::chrono::steady_clock::now() - changed >= std::chrono::milliseconds(500)) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  uint64_t sent = 0, failed = 0;
  bool have_t0 = false;
  uint64_t log_t0 = 0;
  const auto wall_t0 = std::chrono::steady_clock::now();
  reader.ForEachMessage({}, [&](const recording::MessageView& m) {
    if (dds::Shutdown::Requested()) return;
    auto it = writers.find(m.channel_id);
    if (it == writers.end()) return;
    if (!have_t0) {
      have_t0 = true;
      log_t0 = m.log_time_ns;
    }
    if (!o.afap) {
      const double dt_s = static_cast<double>(m.log_time_ns - log_t0) * 1e-9 / o.rate;
      std::this_thread::sleep_until(wall_t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(dt_s)));
    }
    try {
      it->second->Write(m.data);
      ++sent;
    } catch (const std::exception& e) {
      if (failed++ == 0) std::cerr << "rockex replay: write failed: " << e.what() << " (further failures counted)\n";
    }
  });
  for (auto& [id, w] : writers) dds_wait_for_acks(w->get(), DDS_SECS(5));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_t0).count();
  std::cout << "replayed " << sent << " messages on " << writers.size() << " topics to " << partition << " in "
            << wall << " s (" << failed << " failed)\n";
  return failed == 0 ? 0 : 1;
}

const cli::Registrar kReplay{"replay", "republish a recording on DDS with its original timing",
                             [](CLI::App& app, const util::CommonOptions& common) {
                               auto o = std::make_shared<ReplayOptions>();
                               app.add_option("file", o->file, "MCAP recording")->required()->check(CLI::ExistingFile);
                               auto* rate = app.add_option("--rate", o->rate, "speed factor of the original timing")
                                                ->capture_default_str();
                               app.add_flag("--as-fast-as-possible", o->afap, "no timing: publish back to back")
                                   ->excludes(rate);
                               app.add_option("--topics", o->topics, "only these topics (dds names)")->delimiter(',');
                               app.add_option("--wait-readers-s", o->wait_readers_s,
                                              "wait this long for readers to match before publishing")
                                   ->capture_default_str();
                               return [o, &common] { return RunReplay(*o, common); };
                             }};
}  // namespace
