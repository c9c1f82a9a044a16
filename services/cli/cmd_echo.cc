// rockex-cli-requires: rockex_dds
// `rockex echo TOPIC [--rig R]`: prints every sample of a rockex topic as one
// JSON line with every field, as `ros2 topic echo` does.
#include <iostream>

#include "cli/command.h"
#include "dds/catalog.h"
#include "dds/error.h"
#include "dds/types.h"
#include "dds/waitset.h"

namespace {
using namespace rockex;

struct EchoOptions {
  std::string topic;
  int count = -1;
  double timeout_s = -1;
  bool volatile_only = false;
};

int RunEcho(const EchoOptions& o, const util::CommonOptions& common) {
  const dds::TopicEntry* entry = dds::FindTopic(o.topic);
  if (entry == nullptr) {
    std::cerr << "rockex echo: error: unknown topic '" << o.topic << "'; known:";
    for (const auto& e : dds::Catalog()) std::cerr << " " << e.topic;
    std::cerr << "\n";
    return util::kUsageError;
  }
  dds::Shutdown::Install();
  dds::Participant p(common.domain, common.dds_config);
  const std::string partition = entry->model_partition ? dds::kModelPartition : dds::RigPartition(common.rig);
  // Transient-local so late joiners see status topics; it still matches volatile writers.
  dds::Qos qos = o.volatile_only ? dds::profile::Sensor(256) : dds::profile::Status(256);
  if (o.volatile_only) qos.KeepLast(256);
  auto reader = entry->make_reader(p, partition, qos);
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(reader->condition(), 1);
  ws.Attach(guard.get(), 2);
  int printed = 0;
  const auto deadline = o.timeout_s < 0 ? std::chrono::steady_clock::time_point::max()
                                        : std::chrono::steady_clock::now() +
                                              std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                  std::chrono::duration<double>(o.timeout_s));
  while (!dds::Shutdown::Requested() && (o.count < 0 || printed < o.count)) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    ws.Wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(500)));
    for (auto& j : reader->Take()) {
      std::cout << j.dump() << "\n";
      ++printed;
      if (o.count >= 0 && printed >= o.count) break;
    }
    std::cout.flush();
  }
  return (o.count >= 0 && printed < o.count) ? 1 : 0;
}

const cli::Registrar kEcho{"echo", "print samples of a topic as JSON lines",
                           [](CLI::App& app, const util::CommonOptions& common) {
                             auto o = std::make_shared<EchoOptions>();
                             app.add_option("topic", o->topic, "topic name, e.g. RockPose, BucketState, ModelStatus")
                                 ->required();
                             app.add_option("--count", o->count, "exit after this many samples (exit 1 if fewer)");
                             app.add_option("--timeout", o->timeout_s, "exit after this many seconds");
                             app.add_flag("--volatile", o->volatile_only, "do not ask for transient-local history");
                             return [o, &common] { return RunEcho(*o, common); };
                           }};
}  // namespace
