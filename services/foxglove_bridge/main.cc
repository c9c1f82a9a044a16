// rockex-foxglove_bridge: one or several rigs live in Foxglove (or
// Lichtblick) over the Foxglove WebSocket protocol. Every rig topic is a
// channel (cdr, omgidl schema as in the recorder's MCAP files), plus each
// rig's derived scene and transforms (rig_feed.h); times are rig time.
// Wiring only: DDS readers -> RigFeed -> BridgeCore <- WsServer.
//
// stdout (for scripts and tests): "listening <address>:<port>" once bound,
// "ready foxglove_bridge" once the readers exist, and at exit
// "summary samples=<n> clients=<n> malformed=<n> dropped=<n> stalled=<n>".
#include <dds/dds.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <thread>

#include <spdlog/spdlog.h>

#include "dds/catalog.h"
#include "dds/raw.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "rig_schema/rig_schema.h"
#include "services/foxglove_bridge/bridge_core.h"
#include "services/foxglove_bridge/rig_feed.h"
#include "services/foxglove_bridge/ws_server.h"
#include "util/cli.h"
#include "util/logging.h"
#include "util/ready.h"

namespace {
using namespace rockex;
using namespace rockex::foxglove;
using Clock = std::chrono::steady_clock;

struct UsageError : std::invalid_argument, util::UsageErrorTag {
  using std::invalid_argument::invalid_argument;
};

struct Options {
  std::vector<std::string> rigs;
  WsServerOptions server;
  std::size_t queue_depth = 1024;
  int history_depth = 64;
  double scene_rate_hz = 20.0;
  double stats_interval_s = 10.0;
  double stall_timeout_s = 5.0;
};

int Run(const Options& o, const util::CommonOptions& common) {
  if (o.rigs.empty()) throw UsageError("at least one --rig");
  ServerInfo info;
  info.name = "rockex-foxglove_bridge";
  // One rig: its clock is the server's time. Several: each message keeps its
  // own rig's time, and no single server time is declared.
  info.time = o.rigs.size() == 1;
  std::string rig_list;
  for (const auto& r : o.rigs) rig_list += (rig_list.empty() ? "" : ",") + r;
  info.metadata = {{"rigs", rig_list}, {"domain", std::to_string(common.domain)}};
  info.session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
  BridgeLimits limits;
  limits.max_queued_messages = o.queue_depth;
  limits.stall_timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(o.stall_timeout_s));
  BridgeCore core(info, limits);

  const auto entries = rig_schema::RigTopicEntries();
  RigFeedOptions feed_options;
  feed_options.min_scene_interval = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / o.scene_rate_hz));
  std::vector<std::unique_ptr<RigFeed>> feeds;
  for (const auto& rig : o.rigs) {
    try {
      feeds.push_back(std::make_unique<RigFeed>(core, rig, rig_schema::ToTopicSpecs(entries, rig), feed_options));
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }

  dds::Participant p(common.domain, common.dds_config);
  struct Source {
    std::size_t feed, topic;
    std::unique_ptr<dds::RawReader> reader;
  };
  std::vector<Source> sources;
  for (std::size_t f = 0; f < o.rigs.size(); ++f) {
    for (std::size_t i = 0; i < entries.size(); ++i) {
      // Transient-local on status topics: the current episode, estimate and
      // decision arrive at start, not at the next step.
      sources.push_back({f, i,
                         std::make_unique<dds::RawReader>(p, entries[i]->descriptor, entries[i]->topic,
                                                          dds::RigPartition(o.rigs[f]),
                                                          dds::ReaderQos(*entries[i], o.history_depth))});
    }
  }
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  for (std::size_t s = 0; s < sources.size(); ++s) ws.Attach(sources[s].reader->condition(), static_cast<intptr_t>(s + 1));
  ws.Attach(guard.get(), 0);

  std::unique_ptr<WsServer> server_owner;
  try {
    server_owner = std::make_unique<WsServer>(core, o.server);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  WsServer& server = *server_owner;
  std::thread net([&] { server.Run(); });
  spdlog::info("serving rigs {} on ws://{}:{} ({} channels, queue {} per client, stuck clients closed after {} s)",
               rig_list, o.server.address, server.port(), core.channels().size(), o.queue_depth, o.stall_timeout_s);
  std::printf("listening %s:%u\n", o.server.address.c_str(), static_cast<unsigned>(server.port()));
  util::AnnounceReady("foxglove_bridge");

  const auto interval = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.stats_interval_s));
  auto next_stats = Clock::now() + interval;
  std::map<uint64_t, uint64_t> reported_drops;
  auto log_stats = [&] {
    uint64_t samples = 0;
    for (const auto& f : feeds) samples += f->stats().samples;
    const auto stats = core.Stats();
    for (const auto& c : stats) {
      const uint64_t d = c.dropped + c.dropped_status;
      if (d > reported_drops[c.id]) {
        spdlog::warn("client {} ({}): dropped {} messages and {} statuses so far (queue {}/{}, high water {})", c.id,
                     c.peer, c.dropped, c.dropped_status, c.queue_depth, o.queue_depth, c.queue_high_water);
        reported_drops[c.id] = d;
      }
    }
    spdlog::info("{} samples, {} clients", samples, stats.size());
  };
  while (!dds::Shutdown::Requested()) {
    ws.Wait(std::chrono::milliseconds(200));
    for (bool any = true; any;) {
      any = false;
      for (auto& s : sources) {
        auto samples = s.reader->Take(256);
        for (auto& sample : samples) {
          if (sample.valid_data) feeds[s.feed]->OnSample(s.topic, sample.cdr);
        }
        any |= !samples.empty();
      }
    }
    if (Clock::now() >= next_stats) {
      log_stats();
      next_stats = Clock::now() + interval;
    }
  }
  server.Stop();
  net.join();
  log_stats();
  uint64_t samples = 0;
  for (const auto& f : feeds) samples += f->stats().samples;
  const BridgeTotals totals = core.Totals();
  spdlog::info("stopped: {} samples, {} clients served, dropped {} messages and {} statuses, {} malformed, {} stalled",
               samples, totals.clients, totals.dropped, totals.dropped_status, totals.malformed, totals.stalled);
  std::printf("summary samples=%llu clients=%llu malformed=%llu dropped=%llu stalled=%llu\n",
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(totals.clients),
              static_cast<unsigned long long>(totals.malformed), static_cast<unsigned long long>(totals.dropped),
              static_cast<unsigned long long>(totals.stalled));
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex Foxglove bridge: rigs live over the Foxglove WebSocket protocol", "rockex-foxglove_bridge"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  // Several rigs: --rig replaces the common single-rig flag.
  app.remove_option(app.get_option("--rig"));
  Options o;
  o.rigs = {common.rig};
  app.add_option("--rig", o.rigs, "rig id(s), repeatable or comma-separated (env ROCKEX_RIG)")
      ->delimiter(',')
      ->capture_default_str();
  app.add_option("--port", o.server.port, "WebSocket port (0: any free port)")->capture_default_str();
  app.add_option("--address", o.server.address, "address to listen on")->capture_default_str();
  app.add_option("--queue-depth", o.queue_depth, "messages queued per client before the oldest are dropped")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 20))
      ->capture_default_str();
  app.add_option("--max-clients", o.server.max_clients, "clients at once")
      ->check(CLI::Range(std::size_t{1}, std::size_t{10000}))
      ->capture_default_str();
  app.add_option("--max-message-bytes", o.server.max_message_bytes,
                 "largest client message kept; a larger one is discarded and answered with an error status")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 30))
      ->capture_default_str();
  app.add_option("--stall-timeout-s", o.stall_timeout_s,
                 "close a client none of whose frames could be written for this long (it stopped reading)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--history-depth", o.history_depth, "DDS reader history per topic (keep-last)")
      ->check(CLI::Range(1, 1 << 16))
      ->capture_default_str();
  app.add_option("--scene-rate-hz", o.scene_rate_hz, "most scene updates per second from the pose streams")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--stats-interval-s", o.stats_interval_s, "log counters this often (s)")
      ->check(util::Positive())
      ->capture_default_str();
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("foxglove_bridge", o.rigs.empty() ? "" : o.rigs.front(), common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    std::cerr << "rockex-foxglove_bridge: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
