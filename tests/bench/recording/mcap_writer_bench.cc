// MCAP writing throughput for RockPose-sized samples (72 bytes of CDR), one
// message per Write(), against the floor of one raw write(2) of the same
// record size per message, measured in the same run. Also recovery and
// indexed reading of the file written.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "recording/mcap_reader.h"
#include "recording/mcap_recover.h"
#include "recording/mcap_writer.h"

namespace {

using namespace rockex::recording;

constexpr size_t kPayloadBytes = 64;  // rockex::RockPose as Cyclone serializes it (4-byte header + 57 + padding)
constexpr size_t kRecordBytes = 9 + 22 + kPayloadBytes;

std::string TempFile(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("rockex_bench_" + name + "_" + std::to_string(::getpid()))).string();
}

std::vector<uint8_t> Payload() {
  std::vector<uint8_t> p(kPayloadBytes);
  for (size_t i = 0; i < p.size(); ++i) p[i] = static_cast<uint8_t>(i * 13 + 1);
  return p;
}

// Baseline: one write(2) per message of the same record size.
void BM_RawWriteSyscall(benchmark::State& state) {
  const std::string path = TempFile("raw");
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  std::vector<uint8_t> rec(kRecordBytes, 0x5A);
  for (auto _ : state) {
    if (::write(fd, rec.data(), rec.size()) != static_cast<ssize_t>(rec.size())) state.SkipWithError("write");
  }
  ::close(fd);
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(kRecordBytes));
}
BENCHMARK(BM_RawWriteSyscall)->UseRealTime();

void WriteMessages(benchmark::State& state, bool write_through) {
  const std::string path = TempFile(write_through ? "through" : "buffered");
  McapWriterOptions o;
  o.write_through = write_through;
  const auto payload = Payload();
  {
    McapWriter w(path, o);
    uint16_t s = w.AddSchema({0, "rockex::RockPose", "omgidl", "module rockex { struct RockPose { long a; }; };"});
    uint16_t c = w.AddChannel({0, s, "RockPose", "cdr", {{"partition", "rig/rig1"}}});
    uint64_t t = 0;
    for (auto _ : state) {
      ++t;
      w.Write(c, static_cast<uint32_t>(t), t * 1000, t * 1000, payload);
    }
    w.Close();
    state.counters["file_MB"] = static_cast<double>(w.size_bytes()) / 1e6;
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(kRecordBytes));
}

void BM_McapWriteThrough(benchmark::State& state) { WriteMessages(state, true); }
BENCHMARK(BM_McapWriteThrough)->UseRealTime();

void BM_McapWriteBuffered(benchmark::State& state) { WriteMessages(state, false); }
BENCHMARK(BM_McapWriteBuffered)->UseRealTime();

// Recover and read a file of state.range(0) messages (as after a crash: no summary).
std::string MakeCrashedFile(int64_t n) {
  const std::string path = TempFile("crashed");
  McapWriterOptions o;
  o.write_through = false;
  McapWriter w(path, o);
  uint16_t s = w.AddSchema({0, "rockex::RockPose", "omgidl", "module rockex { struct RockPose { long a; }; };"});
  uint16_t c = w.AddChannel({0, s, "RockPose", "cdr", {}});
  const auto payload = Payload();
  for (int64_t k = 0; k < n; ++k) w.Write(c, static_cast<uint32_t>(k), static_cast<uint64_t>(k) * 1000, 0, payload);
  w.Flush();
  std::filesystem::copy_file(path, path + ".cut", std::filesystem::copy_options::overwrite_existing);
  w.Close();
  std::filesystem::remove(path);
  return path + ".cut";
}

void BM_Recover(benchmark::State& state) {
  const std::string in = MakeCrashedFile(state.range(0));
  const std::string out = TempFile("recovered");
  for (auto _ : state) benchmark::DoNotOptimize(Recover(in, out).messages);
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * state.range(0) * static_cast<int64_t>(kRecordBytes));
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}
BENCHMARK(BM_Recover)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_IndexedRead(benchmark::State& state) {
  const std::string in = MakeCrashedFile(state.range(0));
  const std::string out = TempFile("indexed");
  Recover(in, out);
  McapReader reader(out);
  for (auto _ : state) {
    uint64_t bytes = 0;
    reader.ForEachMessage({}, [&](const MessageView& m) { bytes += m.data.size(); });
    benchmark::DoNotOptimize(bytes);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  std::filesystem::remove(in);
  std::filesystem::remove(out);
}
BENCHMARK(BM_IndexedRead)->Arg(200000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
