// Sustained recorder throughput through DDS: this process publishes N
// RockPose samples (reliable, keep-all: the writer is throttled by the
// recorder's acknowledgements, never ahead of it) as fast as it can to a
// rockex-recorder process; the time is from the first write until every
// sample is acknowledged; then the recorder is stopped and its summary read.
// Counters: msgs_per_s, MB_per_s (MCAP bytes written per second), and
// recorded / dropped / lost, which must be N / 0 / 0 ("zero drops").
// Run: build-<you>/bench/recorder_bench (needs build-<you>/bin/rockex-recorder).
#include <benchmark/benchmark.h>
#include <dds/dds.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <sstream>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "process.h"

namespace {
namespace fs = std::filesystem;
using namespace rockex;
using namespace std::chrono_literals;

uint64_t Field(const std::string& line, const std::string& key) {
  const auto p = line.find(key + "=");
  return p == std::string::npos ? 0 : std::stoull(line.substr(p + key.size() + 1));
}

void BM_RecorderSustained(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int domain = test::TestDomain();
  const std::string rig = "bench" + std::to_string(::getpid());
  const fs::path dir = fs::temp_directory_path() / ("recorder_bench_" + std::to_string(::getpid()));
  for (auto _ : state) {
    fs::remove_all(dir);
    test::Process recorder({test::BinPath("rockex-recorder"), "--domain", std::to_string(domain), "--rig", rig, "--out",
                            dir.string(), "--rotate", "none", "--log-level", "warn"});
    if (!recorder.WaitFor("recording", 20s)) {
      state.SkipWithError("recorder did not start");
      return;
    }
    dds::Participant p(domain);
    dds::Qos q = dds::profile::Sensor();
    q.KeepAll().Reliable(DDS_SECS(10));
    dds::Writer<rockex_RockPose> w(p, dds::RigPartition(rig), q);
    if (!w.WaitForReaders(1, 20s)) {
      state.SkipWithError("recorder did not match");
      return;
    }
    rockex_RockPose s{};
    s.body_id = 1;
    s.tracking_valid = true;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 1; i <= n; ++i) {
      s.frame_number = static_cast<uint64_t>(i);
      s.stamp_ns = i * 8'333'333LL;
      s.x_m = 1e-6 * i;
      w.Write(s);
    }
    dds_wait_for_acks(w.get(), DDS_SECS(60));
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(secs);
    recorder.Signal(SIGTERM);
    std::string summary;
    while (auto line = recorder.ReadLine(30s)) {
      if (line->rfind("summary", 0) == 0) summary = *line;
    }
    recorder.Wait(30s);
    uint64_t file_bytes = 0;
    for (const auto& e : fs::directory_iterator(dir)) file_bytes += fs::file_size(e.path());
    const uint64_t recorded = Field(summary, "messages");
    const double write_span_s = static_cast<double>(Field(summary, "last_ns") - Field(summary, "first_ns")) * 1e-9;
    state.counters["msgs_per_s"] = n / secs;
    state.counters["MB_per_s"] = static_cast<double>(file_bytes) * 1e-6 / secs;
    state.counters["recorded"] = static_cast<double>(recorded);
    state.counters["dropped"] = static_cast<double>(Field(summary, "dropped") + Field(summary, "lost") + (n - recorded));
    state.counters["write_span_s"] = write_span_s;
    state.counters["bytes_per_msg"] = static_cast<double>(file_bytes) / n;
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_RecorderSustained)->Arg(200000)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
