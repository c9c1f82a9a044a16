// rockex_sim speed with the default pit and grains: soil settling, cached
// reset, and the real-time factor (simulated s per wall s) while the bucket
// pushes through the soil, against the same world idling as the baseline.
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>

#include "sim/world.h"

namespace rockex::sim {
namespace {

constexpr double kDt_s = 1.0 / 125.0;  // servo period

double CpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Uncached reset: a new World (empty cache) per iteration.
void BM_ResetUncached(benchmark::State& state) {
  std::uint64_t seed = 100;
  double soil_sim = 0, soil_wall = 0, rock_sim = 0, grains = 0;
  for (auto _ : state) {
    World world{WorldConfig{}};
    Scenario sc;
    sc.seed = seed++;
    const ResetResult r = world.Reset(sc);
    soil_sim += r.soil_settle_sim_s;
    soil_wall += r.soil_settle_wall_s;
    rock_sim += r.rock_settle_sim_s;
    grains = r.grain_count;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["soil_settle_sim_s"] = soil_sim / n;
  state.counters["soil_settle_wall_s"] = soil_wall / n;
  state.counters["rock_settle_sim_s"] = rock_sim / n;
  state.counters["grains_in_scene"] = grains;
  state.counters["grains_configured"] = WorldConfig{}.soil.grain_count;
}
BENCHMARK(BM_ResetUncached)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// Cached reset: the soil comes from memory; only rock + bucket settle.
void BM_ResetCached(benchmark::State& state) {
  World world{WorldConfig{}};
  Scenario sc;
  world.Reset(sc);
  double rock_sim = 0;
  for (auto _ : state) rock_sim += world.Reset(sc).rock_settle_sim_s;
  state.counters["rock_settle_sim_s"] = rock_sim / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ResetCached)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// Servo steps with the bucket moving at speed_mm_s (arg) through the soil
// behind and into the rock for 4 s simulated (0 mm/s: idle baseline, the pile
// asleep, if it sleeps); ccd (arg 2) toggles continuous collision. Counters: rtf_wall / rtf_cpu = simulated s per wall / CPU s.
void BM_Push(benchmark::State& state) {
  const double speed_mps = static_cast<double>(state.range(0)) * 1e-3;
  WorldConfig config;
  config.solver.continuous_collision = state.range(1) != 0;
  World world{config};
  const ResetResult r = world.Reset(Scenario{});
  double sim = 0, wall = 0, cpu = 0;
  Pose2 target = r.bucket_start;
  for (auto _ : state) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = CpuSeconds();
    for (int k = 0; k < 500; ++k) {
      target.x_m += speed_mps * kDt_s;
      world.Step(target, kDt_s);
    }
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    cpu += CpuSeconds() - c0;
    sim += 500 * kDt_s;
    benchmark::DoNotOptimize(world.State());
  }
  state.counters["rtf_wall"] = sim / wall;
  state.counters["rtf_cpu"] = sim / cpu;
  state.counters["ms_per_servo_step"] = 1e3 * wall / (sim / kDt_s);
  state.counters["rock_dx_m"] = world.State().rock.x_m - r.state.rock.x_m;
}
BENCHMARK(BM_Push)->ArgNames({"speed_mm_s", "ccd"})->Args({0, 1})->Args({20, 1})->Args({50, 1})->Args({20, 0})->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

// World::State() (ground truth: rock-in-bucket, and the clearance, which
// walks the pit-supported grains through their contacts) against one servo
// step of a 20 mm/s push, in the same run: counter state_per_servo_step is
// the ratio. rig_sim calls State() a few times per servo step.
void BM_GroundTruth(benchmark::State& state) {
  World world{WorldConfig{}};
  const ResetResult r = world.Reset(Scenario{});
  Pose2 target = r.bucket_start;
  const auto w0 = std::chrono::steady_clock::now();
  for (int k = 0; k < 250; ++k) {
    target.x_m += 0.02 * kDt_s;
    world.Step(target, kDt_s);
  }
  const double step_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() / 250;
  double wall = 0;
  long calls = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(world.State());
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++calls;
  }
  state.counters["us_per_state"] = 1e6 * wall / calls;
  state.counters["us_per_servo_step"] = 1e6 * step_s;
  state.counters["state_per_servo_step"] = (wall / calls) / step_s;
}
BENCHMARK(BM_GroundTruth)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace rockex::sim

BENCHMARK_MAIN();
