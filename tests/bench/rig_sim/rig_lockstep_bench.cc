// The simulated rig's real-time factor for the default pit and grains
// (target >= 2x), two ways in the same run:
//  - BM_InProcess: RigCore stepped directly (no DDS), the bucket pushing
//    30 mm/s through the soil behind the rock: the physics' own rate.
//  - BM_LockStepDds: rockex-rig_sim + rockex-arm_driver (sim backend) as
//    processes, the same push as four 1 s RELATIVE commands of 3 cm each,
//    every servo setpoint a DDS round trip (setpoint -> step -> feedback).
//    rtf_wall = rig seconds per wall second; rtf_cpu = rig seconds per CPU
//    second of rig_sim; setpoints_per_s; dds_vs_inproc = rtf_wall ratio to
//    BM_InProcess of the same run (call it first: --benchmark_filter order).
// Run by hand: build-*/bench/rig_lockstep_bench (about a minute).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>

#include "rig_harness.h"
#include "services/rig_sim/rig_core.h"

namespace rockex {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr double kDt_s = 0.008;
constexpr double kPushMps = 0.03;
constexpr int kCommands = 4;
double g_inproc_rtf_wall = 0.0;

double SelfCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string CacheDir() {
  const auto d = std::filesystem::temp_directory_path() / "rockex-rig_sim-bench-cache";
  std::filesystem::create_directories(d);
  return d.string();
}

void BM_InProcess(benchmark::State& state) {
  rig_sim::RigConfig c;
  c.world.cache_dir = CacheDir();
  rig_sim::RigCore rig(c);
  rig_sim::ResetRequest q;
  const auto r = rig.Reset(q);
  if (r.status != rig_sim::kResetOk) {
    state.SkipWithError(r.error.c_str());
    return;
  }
  double sim = 0, wall = 0, cpu = 0;
  uint64_t seq = 1;
  for (auto _ : state) {
    rig.Reset(q);  // cached soil
    sim::Pose2 target = r.result.bucket_start;
    const auto w0 = Clock::now();
    const double c0 = SelfCpuSeconds();
    for (int k = 0; k < kCommands * 125; ++k) {
      target.x_m += kPushMps * kDt_s;
      benchmark::DoNotOptimize(rig.OnSetpoint(rig_sim::ArmSetpoint{seq++, rig_sim::ToArmPose(target), {}, kDt_s}));
    }
    wall += std::chrono::duration<double>(Clock::now() - w0).count();
    cpu += SelfCpuSeconds() - c0;
    sim += kCommands * 125 * kDt_s;
  }
  g_inproc_rtf_wall = sim / wall;
  state.counters["rtf_wall"] = sim / wall;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["setpoints_per_s"] = sim / kDt_s / wall;
}
BENCHMARK(BM_InProcess)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

void BM_LockStepDds(benchmark::State& state) {
  const std::string rig = "bench-" + std::to_string(getpid());
  test::RigProcessOptions o;
  o.rig = rig;
  o.with_bridge = false;
  o.work_dir = (std::filesystem::temp_directory_path() / ("rockex-rig-bench-" + std::to_string(getpid()))).string();
  o.cache_dir = CacheDir();
  test::RigProcesses procs(o);
  test::RigClient client(rig);
  if (!client.Connect(60s)) {
    state.SkipWithError("rig did not come up");
    return;
  }
  double sim = 0, wall = 0, cpu = 0, reset_wall = 0;
  uint32_t episode = 1;
  for (auto _ : state) {
    const auto r0 = Clock::now();
    const auto reset = client.Reset(episode++, "train_large", 1, 60s);
    reset_wall += std::chrono::duration<double>(Clock::now() - r0).count();
    if (!reset.ok) {
      state.SkipWithError(reset.error.c_str());
      return;
    }
    const int64_t t0_ns = reset.idle.stamp_ns;
    const double c0 = test::ProcessCpuSeconds(procs.rig_sim().pid());
    const auto w0 = Clock::now();
    std::optional<rockex_BucketState> done;
    for (int k = 0; k < kCommands; ++k) {
      done = client.Relative(kPushMps, 0.0, 0.0, 1.0, 60s);
      if (!done) {
        state.SkipWithError("command did not complete");
        return;
      }
    }
    wall += std::chrono::duration<double>(Clock::now() - w0).count();
    cpu += test::ProcessCpuSeconds(procs.rig_sim().pid()) - c0;
    sim += static_cast<double>(done->stamp_ns - t0_ns) * 1e-9;
  }
  state.counters["rtf_wall"] = sim / wall;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["setpoints_per_s"] = sim / kDt_s / wall;
  state.counters["reset_wall_s"] = reset_wall / static_cast<double>(state.iterations());
  if (g_inproc_rtf_wall > 0) state.counters["dds_vs_inproc"] = (sim / wall) / g_inproc_rtf_wall;
  procs.Stop();
  std::filesystem::remove_all(o.work_dir);
}
BENCHMARK(BM_LockStepDds)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

}  // namespace
}  // namespace rockex

BENCHMARK_MAIN();
