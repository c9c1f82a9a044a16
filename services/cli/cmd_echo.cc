// rockex-cli-requires: rockex_dds
// `rockex echo TOPIC [--rig R]`: prints every sample of a rockex topic as one
// JSON line with every field, as `ros2 topic echo` does. The reader's QoS
// comes from the topic table (dds::ReaderQos), so it matches the topic's
// writers on every topic without flags; a writer that is found but refused
// because of its QoS is named on stderr with the policy DDS blames.
#include <iostream>

#include "cli/command.h"
#include "dds/catalog.h"
#include "dds/error.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "util/quote.h"
#include "util/suggest.h"

namespace {
using namespace rockex;
using Clock = std::chrono::steady_clock;

struct EchoOptions {
  std::string topic;
  int count = -1;
  double timeout_s = -1;
  bool volatile_only = false;
};

// How long echo waits for a first writer before saying that it has none.
constexpr std::chrono::seconds kNoWriterNotice{5};

std::string ReaderQosText(const dds::TopicEntry& entry, bool history) {
  const bool transient = history && entry.writer_profile == dds::WriterProfile::kStatus;
  return std::string("reliable, ") + (transient ? "transient-local" : "volatile");
}

int RunEcho(const EchoOptions& o, const util::CommonOptions& common) {
  const dds::TopicEntry* entry = dds::FindTopic(o.topic);
  if (entry == nullptr) {
    std::vector<std::string> names;
    for (const auto& e : dds::Catalog()) names.push_back(e.topic);
    std::cerr << "rockex echo: error: unknown topic " << util::QuotePrefix(o.topic);
    if (const auto near = util::NearestName(o.topic, names)) std::cerr << "; did you mean '" << *near << "'?";
    std::cerr << " known:";
    for (const auto& n : names) std::cerr << " " << n;
    std::cerr << "\n";
    return util::kUsageError;
  }
  dds::Shutdown::Install();
  dds::Participant p(common.domain, common.dds_config);
  const std::string partition = entry->model_partition ? dds::kModelPartition : dds::RigPartition(common.rig);
  auto reader = entry->make_reader(p, partition, dds::ReaderQos(*entry, 256, !o.volatile_only));
  dds::Check(dds_set_status_mask(reader->reader(), DDS_REQUESTED_INCOMPATIBLE_QOS_STATUS), "status mask");
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(reader->condition(), 1);
  ws.Attach(guard.get(), 2);
  ws.Attach(reader->reader(), 3);
  int printed = 0;
  const auto start = Clock::now();
  const auto deadline = o.timeout_s < 0 ? Clock::time_point::max()
                                        : start + std::chrono::duration_cast<Clock::duration>(
                                                      std::chrono::duration<double>(o.timeout_s));
  bool said_no_writer = false;
  uint32_t incompatible_reported = 0;
  const auto where = "'" + entry->topic + "' in partition '" + partition + "' on domain " +
                     std::to_string(common.domain);
  while (!dds::Shutdown::Requested() && (o.count < 0 || printed < o.count)) {
    const auto now = Clock::now();
    if (now >= deadline) break;
    ws.Wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(500)));
    if (const auto bad = dds::NewRequestedIncompatibleQos(reader->reader());
        bad && bad->total_count > incompatible_reported) {
      incompatible_reported = bad->total_count;
      std::cerr << "rockex echo: a writer of " << where << " does not match this reader ("
                << ReaderQosText(*entry, !o.volatile_only) << "): incompatible " << bad->last_policy << " QoS\n";
    }
    if (!said_no_writer && printed == 0 && Clock::now() - start >= kNoWriterNotice) {
      said_no_writer = true;
      dds_subscription_matched_status_t m{};
      if (dds_get_subscription_matched_status(reader->reader(), &m) == DDS_RETCODE_OK && m.total_count == 0) {
        std::cerr << "rockex echo: no writer of " << where << " yet (`rockex topics` lists what is there)\n";
      }
    }
    for (auto& j : reader->Take()) {
      std::cout << j.dump() << "\n";
      ++printed;
      if (o.count >= 0 && printed >= o.count) break;
    }
    std::cout.flush();
  }
  if (o.count >= 0 && printed < o.count) {
    std::cerr << "rockex echo: " << printed << " of " << o.count << " samples of " << where << "\n";
    return 1;
  }
  return 0;
}

const cli::Registrar kEcho{"echo", "print samples of a topic as JSON lines",
                           [](CLI::App& app, const util::CommonOptions& common) {
                             auto o = std::make_shared<EchoOptions>();
                             app.add_option("topic", o->topic, "topic name, e.g. RockPose, BucketState, ModelStatus")
                                 ->required();
                             app.add_option("--count", o->count, "exit after this many samples (exit 1 if fewer)");
                             app.add_option("--timeout", o->timeout_s, "exit after this many seconds");
                             app.add_flag("--volatile", o->volatile_only,
                                          "on status topics, do not ask for the samples written before echo started "
                                          "(the QoS is otherwise chosen per topic; no flag is needed to match)");
                             return [o, &common] { return RunEcho(*o, common); };
                           }};
}  // namespace
