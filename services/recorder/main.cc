// rockex-recorder: records every topic of one rig (partition rig/<rig>) into
// MCAP files (RecorderCore), losing nothing: a reader thread takes raw CDR
// samples from a waitset into a bounded queue, a writer thread writes them.
// Anything dropped (queue full, or reported lost by DDS) is counted, logged
// and printed at exit; tests require 0. SIGTERM/SIGINT: drain DDS and the
// queue, close the file with its summary. SIGKILL: the open file is
// recoverable (`rockex mcap recover`), every written message in it.
//
// stdout (for scripts and tests): "recording <n> topics on <partition> into <dir>"
// once the readers exist, "file <path>" per file begun, with --report-written
// "written <n> <topic>=<n> ..." (messages in the file, total and per topic)
// after each batch the writer thread wrote (a test's readiness signal), and at exit
// "summary messages=<n> bytes=<n> dropped=<n> lost=<n> files=<n> first_ns=<t> last_ns=<t>".
#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "dds/raw.h"
#include "dds/types.h"
#include "dds/waitset.h"
#include "scene/scene_stream.h"
#include "services/recorder/bounded_queue.h"
#include "services/recorder/recorder_core.h"
#include "services/recorder/rig_topics.h"
#include "util/cli.h"
#include "util/logging.h"

namespace {
using namespace rockex;
using namespace rockex::recorder;
using Clock = std::chrono::steady_clock;

struct UsageError : std::invalid_argument, util::UsageErrorTag {
  using std::invalid_argument::invalid_argument;
};

struct Options {
  std::string out_dir = ".";
  std::string rotate = "per-episode";
  double max_file_mb = 0.0;
  double max_file_s = 0.0;
  std::size_t queue_depth = 1 << 16;
  int history_depth = 4096;
  double stats_interval_s = 10.0;
  std::vector<std::string> topics;
  bool with_scene = false;
  bool report_written = false;
};

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int Run(const Options& o, const util::CommonOptions& common) {
  RecorderConfig cfg;
  try {
    cfg.mode = ParseRotateMode(o.rotate);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out_dir, ec);
  if (ec || !std::filesystem::is_directory(o.out_dir)) throw UsageError("cannot create --out " + o.out_dir);
  cfg.out_dir = o.out_dir;
  cfg.rig = common.rig;
  cfg.limits.max_file_bytes = static_cast<uint64_t>(o.max_file_mb * 1e6);
  cfg.limits.max_file_duration_ns = static_cast<uint64_t>(o.max_file_s * 1e9);
  std::vector<const dds::TopicEntry*> entries;
  try {
    entries = RigTopicEntries(o.topics);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  // --with-scene: the live view's derived scene channels too (scene::SceneStream,
  // the Foxglove bridge's rule), so a recording shows the same 3-D panel.
  std::vector<TopicSpec> specs = ToTopicSpecs(entries, common.rig);
  std::optional<scene::SceneStream> scene_stream;
  const auto scene_index = static_cast<uint32_t>(specs.size());
  if (o.with_scene) {
    for (auto& t : scene::SceneTopicSpecs(common.rig)) specs.push_back(std::move(t));
    scene_stream.emplace(common.rig);
  }
  std::unique_ptr<RecorderCore> core;
  try {
    core = std::make_unique<RecorderCore>(cfg, specs);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  const std::string partition = dds::RigPartition(common.rig);
  dds::Participant p(common.domain, common.dds_config);
  // Volatile readers: they match volatile and transient-local writers alike
  // (a transient-local reader would not match a volatile writer).
  const dds::Qos qos = dds::profile::Recorder(o.history_depth);
  std::vector<std::unique_ptr<dds::RawReader>> readers;
  int episode_index = -1;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    readers.push_back(std::make_unique<dds::RawReader>(p, entries[i]->descriptor, entries[i]->topic, partition, qos));
    if (entries[i]->topic == "EpisodeEvent") episode_index = static_cast<int>(i);
  }
  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  for (std::size_t i = 0; i < readers.size(); ++i) ws.Attach(readers[i]->condition(), static_cast<intptr_t>(i + 1));
  ws.Attach(guard.get(), 0);

  BoundedQueue<RecordedSample> queue(o.queue_depth);
  std::atomic<uint64_t> lost{0};
  std::atomic<bool> writer_failed{false};
  std::atomic<int64_t> first_ns{0}, last_ns{0};

  spdlog::info("recording {} topics on {} into {} (rotate {}, max {} MB / {} s per file, queue {}, history {})",
               entries.size(), partition, o.out_dir, o.rotate, o.max_file_mb, o.max_file_s, o.queue_depth,
               o.history_depth);
  std::printf("recording %zu topics on %s into %s\n", entries.size(), partition.c_str(), o.out_dir.c_str());
  std::fflush(stdout);

  std::thread writer([&] {
    std::vector<RecordedSample> batch;
    std::size_t files_seen = 0;
    try {
      for (;;) {
        batch.clear();
        const std::size_t n = queue.PopBatch(batch, 1024, std::chrono::milliseconds(100));
        if (n == 0 && queue.closed() && queue.size() == 0) break;
        for (const auto& s : batch) {
          core->Record(s);
          const int64_t t = NowNs();
          if (first_ns.load() == 0) first_ns = t;
          last_ns = t;
        }
        if (o.report_written && n > 0) {
          // Written through to the file: a SIGKILL from here on keeps them.
          std::string line = "written " + std::to_string(core->stats().messages);
          for (std::size_t i = 0; i < specs.size(); ++i) {
            if (core->stats().per_topic[i] > 0) {
              line += " " + specs[i].dds_topic + "=" + std::to_string(core->stats().per_topic[i]);
            }
          }
          std::printf("%s\n", line.c_str());
          std::fflush(stdout);
        }
        const auto files = core->files();
        for (; files_seen < files.size(); ++files_seen) {
          spdlog::info("file {}", files[files_seen]);
          std::printf("file %s\n", files[files_seen].c_str());
          std::fflush(stdout);
        }
      }
      core->Close();
    } catch (const std::exception& e) {
      spdlog::error("writing failed: {}; stopping", e.what());
      writer_failed = true;
      dds::Shutdown::Request();
    }
  });

  // Drain rounds (DrainRound: the order that puts an episode's first
  // samples in its own file).
  std::vector<RecordedSample> round;
  std::vector<scene::SceneMessage> scene_out;
  int64_t now = 0;  // the round's receive time
  auto take = [&](std::size_t i, std::vector<RecordedSample>& out) {
    auto samples = readers[i]->Take(256);
    for (auto& s : samples) {
      if (!s.valid_data) continue;
      RecordedSample r;
      r.topic_index = static_cast<uint32_t>(i);
      r.source_timestamp_ns = s.source_timestamp_ns;
      r.receive_time_ns = now;
      if (static_cast<int>(i) == episode_index) r.episode = ParseEpisodeEvent(s.cdr);
      if (scene_stream) {
        scene_out.clear();
        scene_stream->Feed(entries[i]->topic, s.cdr, scene_out);
      }
      r.cdr = std::move(s.cdr);
      out.push_back(std::move(r));
      for (auto& m : scene_out) {
        RecordedSample d;
        d.topic_index = scene_index + (m.channel == scene::SceneMessage::Channel::kScene ? 0 : 1);
        d.source_timestamp_ns = s.source_timestamp_ns;  // the sample it was drawn from
        d.receive_time_ns = now;
        d.cdr.assign(m.json.begin(), m.json.end());
        out.push_back(std::move(d));
      }
      scene_out.clear();
    }
    return !samples.empty();
  };
  const std::optional<std::size_t> episode_reader =
      episode_index >= 0 ? std::optional<std::size_t>(static_cast<std::size_t>(episode_index)) : std::nullopt;
  auto drain = [&] {
    for (bool any = true; any;) {
      now = NowNs();
      any = DrainRound(readers.size(), episode_reader, take, round);
      for (auto& r : round) queue.TryPush(std::move(r));
    }
  };
  auto poll_lost = [&] {
    for (auto& r : readers) {
      dds_sample_lost_status_t st{};
      if (dds_get_sample_lost_status(r->get(), &st) == DDS_RETCODE_OK && st.total_count_change > 0) {
        lost += static_cast<uint64_t>(st.total_count_change);
      }
    }
  };

  const auto interval = std::chrono::duration<double>(o.stats_interval_s);
  auto next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(interval);
  uint64_t reported_drops = 0;
  while (!dds::Shutdown::Requested()) {
    ws.Wait(std::chrono::milliseconds(200));
    drain();
    if (Clock::now() >= next_stats) {
      poll_lost();
      const uint64_t d = queue.dropped() + lost.load();
      spdlog::log(d > reported_drops ? spdlog::level::warn : spdlog::level::info,
                  "{} messages, {:.1f} MB, dropped {} (queue {} / lost {}), queue high water {}", core->stats().messages,
                  static_cast<double>(core->stats().bytes) * 1e-6, d, queue.dropped(), lost.load(), queue.high_water());
      reported_drops = d;
      next_stats = Clock::now() + std::chrono::duration_cast<Clock::duration>(interval);
    }
  }
  drain();  // what arrived before the signal
  poll_lost();
  queue.Close();
  writer.join();
  const RecorderStats& st = core->stats();
  const uint64_t dropped = queue.dropped();
  spdlog::log(dropped + lost.load() > 0 ? spdlog::level::warn : spdlog::level::info,
              "stopped: {} messages ({:.1f} MB) in {} files, {} episodes begun / {} ended, dropped {}, lost {}",
              st.messages, static_cast<double>(st.bytes) * 1e-6, core->files().size(), st.episodes_begun,
              st.episodes_ended, dropped, lost.load());
  std::printf("summary messages=%llu bytes=%llu dropped=%llu lost=%llu files=%zu first_ns=%lld last_ns=%lld\n",
              static_cast<unsigned long long>(st.messages), static_cast<unsigned long long>(st.bytes),
              static_cast<unsigned long long>(dropped), static_cast<unsigned long long>(lost.load()),
              core->files().size(), static_cast<long long>(first_ns.load()), static_cast<long long>(last_ns.load()));
  std::fflush(stdout);
  return writer_failed ? 1 : 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex recorder: every topic of one rig into MCAP files, nothing lost", "rockex-recorder"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  Options o;
  app.add_option("--out", o.out_dir, "output directory (created)")->capture_default_str();
  app.add_option("--rotate", o.rotate, "per-episode (new file at each EpisodeEvent BEGIN) | size | none")
      ->check(CLI::IsMember({"per-episode", "size", "none"}))
      ->capture_default_str();
  app.add_option("--max-file-mb", o.max_file_mb, "rotate when a file reaches this size (MB; 0: no limit; not with none)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--max-file-s", o.max_file_s, "rotate when a file spans this much log time (s; 0: no limit)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--queue-depth", o.queue_depth, "samples buffered between the DDS and file threads")
      ->check(CLI::Range(std::size_t{1}, std::size_t{1} << 26))
      ->capture_default_str();
  app.add_option("--history-depth", o.history_depth, "DDS reader history per topic (keep-last)")
      ->check(CLI::Range(1, 1 << 20))
      ->capture_default_str();
  app.add_option("--stats-interval-s", o.stats_interval_s, "log counters this often (s)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--topics", o.topics, "record only these rig topics (default: all)")->delimiter(',');
  app.add_flag("--with-scene", o.with_scene,
               "also record the derived 3-D scene (/<rig>/scene, /<rig>/tf: foxglove.SceneUpdate and "
               "FrameTransform as JSON), as the Foxglove bridge serves it");
  app.add_flag("--report-written", o.report_written,
               "print 'written <n> <topic>=<n> ...' on stdout after each batch written to the file");
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("recorder", common.rig, common.log_level);
  try {
    return Run(o, common);
  } catch (const std::exception& e) {
    std::cerr << "rockex-recorder: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
