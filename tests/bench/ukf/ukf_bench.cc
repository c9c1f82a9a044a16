// Benchmarks of the UKF and GP-UKF step with analytic models, isolating the
// filter's own overhead from the rock-motion model's cost.
#include <benchmark/benchmark.h>

#include <cmath>

#include "ukf/gp_ukf.h"
#include "ukf/ukf.h"

namespace {

using namespace rockex;

// Cheap analytic stand-in for the GP: y = f(xi), constant variance.
class AnalyticPredictor final : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool, gp::BatchPrediction& out) override {
    ++calls;
    const Eigen::Index n = in.rows();
    out.mean.resize(n, 3);
    out.variance.setConstant(n, 3, 1e-7);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double k = in(i, 4) / (in(i, 4) + 0.1), phi = in(i, 5), dl = in(i, 6);
      out.mean(i, 0) = (k - 1.0) * dl * std::cos(phi);
      out.mean(i, 1) = (0.5 * k - 1.0) * dl * std::sin(phi);
      out.mean(i, 2) = 0.3 * k * dl;
    }
    return {};
  }
  long calls = 0;
};

// The model alone on an 11-row batch: the floor under the GP-UKF step.
void BM_AnalyticPredictor11Rows(benchmark::State& state) {
  AnalyticPredictor model;
  Eigen::MatrixXd in = Eigen::MatrixXd::Constant(11, 8, 0.1);
  gp::BatchPrediction out;
  for (auto _ : state) {
    model.Predict(in, false, out);
    benchmark::DoNotOptimize(out.mean.data());
  }
}
BENCHMARK(BM_AnalyticPredictor11Rows);

// GP-UKF predict + update (5 states, 11 sigma points, 3 measurements).
void BM_GpUkfStep(benchmark::State& state) {
  AnalyticPredictor model;
  ukf::GpUkfConfig cfg;
  cfg.transition.noise_mode =
      state.range(0) == 0 ? ukf::ProcessNoiseMode::kAtMeanPoint : ukf::ProcessNoiseMode::kWeightedMean;
  ukf::GpUkf filter(model, cfg);
  ukf::RockCovariance p = ukf::RockCovariance::Zero();
  p.diagonal() << 1e-6, 1e-6, 1e-4, 1e-6, 2.5e-3;
  filter.Initialize(ukf::RockState(0.1, 0.0, 0.0, 0.0, 0.12), p);
  const ukf::Command u(0.1, 0.02, 0.0);
  double x = 0.1;
  long steps = 0;
  for (auto _ : state) {
    x -= 0.01;
    const ukf::GpUkfStepResult r = filter.Step(u, ukf::RockMeasurement(x, 0.0, 0.001));
    benchmark::DoNotOptimize(r.nis);
    if (++steps % 50 == 0) {  // keep the filter in a steady regime
      state.PauseTiming();
      filter.Initialize(ukf::RockState(0.1, 0.0, 0.0, 0.0, 0.12), p);
      x = 0.1;
      state.ResumeTiming();
    }
  }
  state.counters["predict_calls_per_step"] =
      benchmark::Counter(static_cast<double>(model.calls) / static_cast<double>(state.iterations()));
}
BENCHMARK(BM_GpUkfStep)->Arg(0)->Arg(1)->ArgName("weighted_q");

// Predict-only (lost tracking) GP-UKF step.
void BM_GpUkfPredictOnly(benchmark::State& state) {
  AnalyticPredictor model;
  ukf::GpUkf filter(model, {});
  ukf::RockCovariance p = ukf::RockCovariance::Identity() * 1e-6;
  const ukf::Command u(0.1, 0.02, 0.0);
  long steps = 0;
  filter.Initialize(ukf::RockState(0.1, 0.0, 0.0, 0.0, 0.12), p);
  for (auto _ : state) {
    benchmark::DoNotOptimize(filter.Predict(u).ok());
    if (++steps % 50 == 0) {
      state.PauseTiming();
      filter.Initialize(ukf::RockState(0.1, 0.0, 0.0, 0.0, 0.12), p);
      state.ResumeTiming();
    }
  }
}
BENCHMARK(BM_GpUkfPredictOnly);

}  // namespace

BENCHMARK_MAIN();
