// GP benchmarks: NLL+gradient evaluation (reused workspace, one-shot, value
// only) and training time per output vs N,
// batched prediction (mean + variance, 3 outputs) vs batch size, with the
// point-by-point prediction as the in-run baseline; the sparse GP (issue 19)
// beside the exact one in the same run: bound+gradient vs NLL+gradient per
// evaluation, training one output, prediction of 11 points (3 outputs) and
// adding rows vs a refit.
//   gp_bench [benchmark flags]
//   gp_bench --write_data=DIR   writes the synthetic datasets (synthetic_<N>.csv,
//                               query_11.csv) for sklearn_baseline.py and exits
#include <benchmark/benchmark.h>

#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "gp/collapsed_bound.h"
#include "gp/inducing_inputs.h"
#include "gp/marginal_likelihood.h"
#include "gp/sparse_training.h"
#include "gp/rock_motion_model.h"
#include "gp/training.h"
#include "rig/dataset.h"
#include "unit/gp/synthetic_data.h"

namespace {

using namespace rockex::gp;

const testing::SyntheticData& Data(int n) {
  static std::map<int, testing::SyntheticData> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, testing::MakeSyntheticData(n, 7)).first;
  return it->second;
}

const testing::SyntheticData& Queries(int n) {
  static std::map<int, testing::SyntheticData> cache;
  auto it = cache.find(n);
  if (it == cache.end()) it = cache.emplace(n, testing::MakeSyntheticData(n, 1234)).first;
  return it->second;
}

// Hyperparameters of the order the fit finds on this data (raw units).
OutputHyperparameters TypicalHyperparameters() {
  OutputHyperparameters hs;
  const double sf2[3] = {1e-4, 5e-5, 1e-3};
  const double sn2[3] = {2.5e-7, 2.5e-7, 2.5e-5};
  for (int j = 0; j < 3; ++j) {
    hs[j].signal_variance = sf2[j];
    hs[j].noise_variance = sn2[j];
    hs[j].length_scales.resize(8);
    hs[j].length_scales << 0.1, 0.06, 0.8, 2.0, 0.07, 1.5, 0.02, 0.2;
  }
  return hs;
}

const RockMotionModel& Model(int n) {
  static std::map<int, std::unique_ptr<RockMotionModel>> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    std::string error;
    it = cache.emplace(n, RockMotionModel::Create(Data(n).inputs, Data(n).outputs, TypicalHyperparameters(), &error))
             .first;
  }
  return *it->second;
}

// One NLL + gradient evaluation as the fit makes it: a reused NllEvaluator.
void BM_NllWithGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  NllEvaluator evaluator(d.inputs, y);
  for (auto _ : state) {
    NllResult r = evaluator.Evaluate(TypicalHyperparameters()[0], true);
    benchmark::DoNotOptimize(r.gradient.data());
  }
}
BENCHMARK(BM_NllWithGradient)->Arg(250)->Arg(500)->Arg(1000)->Arg(2000)->Unit(benchmark::kMillisecond);

// The same through the one-shot NegativeLogMarginalLikelihood, which
// allocates (and page-faults in) its two N x N buffers on every call.
void BM_NllWithGradientOneShot(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  for (auto _ : state) {
    NllResult r = NegativeLogMarginalLikelihood(d.inputs, y, TypicalHyperparameters()[0], true);
    benchmark::DoNotOptimize(r.gradient.data());
  }
}
BENCHMARK(BM_NllWithGradientOneShot)->Arg(1000)->Unit(benchmark::kMillisecond);

// The value alone (the factorisation, no K_y^-1).
void BM_NllValueOnly(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  NllEvaluator evaluator(d.inputs, y);
  for (auto _ : state) {
    NllResult r = evaluator.Evaluate(TypicalHyperparameters()[0], false);
    benchmark::DoNotOptimize(r.value);
  }
}
BENCHMARK(BM_NllValueOnly)->Arg(500)->Arg(1000)->Unit(benchmark::kMillisecond);

// One output (dx_rb), 1 restart (the deterministic start), <= 100 evaluations.
void BM_TrainOneOutput(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  FitOptions o;
  o.restarts = 1;
  o.max_evaluations = 100;
  GpFitResult r;
  for (auto _ : state) {
    r = FitGaussianProcess(d.inputs, y, o);  // used by the counters below: no DoNotOptimize (it garbles doubles here)
  }
  state.counters["nll"] = r.nll;
  state.counters["nll_per_point"] = r.nll / n;
  state.counters["evaluations"] = r.evaluations;
}
BENCHMARK(BM_TrainOneOutput)->Arg(250)->Arg(500)->Arg(1000)->Arg(2000)->Iterations(1)->Unit(benchmark::kMillisecond);

void BM_PredictBatch(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int batch = static_cast<int>(state.range(1));
  const RockMotionModel& model = Model(n);
  const Eigen::MatrixXd& q = Queries(batch).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    const PredictStatus s = model.PredictBatch(q, false, p);
    benchmark::DoNotOptimize(p.variance.data());
    if (!s.ok) state.SkipWithError(s.error.c_str());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_PredictBatch)
    ->ArgsProduct({{250, 500, 1000, 2000}, {1, 11, 64, 1024}})
    ->Unit(benchmark::kMicrosecond);

// The same batches with the local variance calibration installed
// (`rockex train --calibrate-variance`): its cost is one more N x n kernel
// power and two matrix-vector products; compare with BM_PredictBatch.
void BM_PredictBatchCalibrated(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int batch = static_cast<int>(state.range(1));
  static std::map<int, std::unique_ptr<RockMotionModel>> calibrated;
  auto& model = calibrated[n];
  if (!model) {
    const RockMotionModel& plain = Model(n);
    std::string error;
    OutputHyperparameters h;
    for (int j = 0; j < kOutputDim; ++j) h[static_cast<std::size_t>(j)] = plain.hyperparameters(j);
    model = RockMotionModel::Create(plain.training_inputs(), plain.training_outputs(), h, &error);
    model->CalibrateVariances();
  }
  const Eigen::MatrixXd& q = Queries(batch).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    const PredictStatus s = model->PredictBatch(q, false, p);
    benchmark::DoNotOptimize(p.variance.data());
    if (!s.ok) state.SkipWithError(s.error.c_str());
  }
  state.SetItemsProcessed(state.iterations() * batch);
}
BENCHMARK(BM_PredictBatchCalibrated)->ArgsProduct({{500, 1000}, {11}})->Unit(benchmark::kMicrosecond);

// Baseline: the same 11 points predicted one call at a time.
void BM_PredictPointwise11(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RockMotionModel& model = Model(n);
  const Eigen::MatrixXd& q = Queries(11).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    for (int i = 0; i < 11; ++i) {
      model.PredictBatch(q.row(i), false, p);
      benchmark::DoNotOptimize(p.variance.data());
    }
  }
  state.SetItemsProcessed(state.iterations() * 11);
}
BENCHMARK(BM_PredictPointwise11)->Arg(250)->Arg(500)->Arg(1000)->Arg(2000)->Unit(benchmark::kMicrosecond);

void BM_PredictBatchWithGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const RockMotionModel& model = Model(n);
  const Eigen::MatrixXd& q = Queries(11).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    model.PredictBatch(q, true, p);
    benchmark::DoNotOptimize(p.variance_gradient.data());
  }
}
BENCHMARK(BM_PredictBatchWithGradient)->Arg(1000)->Unit(benchmark::kMicrosecond);

// --- sparse (issue 19); each has its exact counterpart above ---

// k-means++ inducing inputs of Data(n) (fixed seed), in raw units.
const Eigen::MatrixXd& Inducing(int n, int m) {
  static std::map<std::pair<int, int>, Eigen::MatrixXd> cache;
  auto it = cache.find({n, m});
  if (it == cache.end()) it = cache.emplace(std::make_pair(n, m), ChooseInducingInputs(Data(n).inputs, m, 3)).first;
  return it->second;
}

const RockMotionModel& SparseModel(int n, int m) {
  static std::map<std::pair<int, int>, std::unique_ptr<RockMotionModel>> cache;
  auto it = cache.find({n, m});
  if (it == cache.end()) {
    std::string error;
    const Eigen::MatrixXd& z = Inducing(n, m);
    it = cache.emplace(std::make_pair(n, m), RockMotionModel::CreateSparse(Data(n).inputs, Data(n).outputs,
                                                                           TypicalHyperparameters(), {z, z, z}, &error))
             .first;
  }
  return *it->second;
}

// Baseline: BM_NllWithGradient at the same N.
void BM_SparseBoundWithGradient(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  CollapsedBoundEvaluator evaluator(d.inputs, y);
  for (auto _ : state) {
    BoundResult r = evaluator.Evaluate(TypicalHyperparameters()[0], Inducing(n, m), true);
    benchmark::DoNotOptimize(r.inducing_gradient.data());
  }
}
BENCHMARK(BM_SparseBoundWithGradient)
    ->ArgsProduct({{1000, 2000}, {128, 256}})
    ->Args({4000, 256})  // rockex train's default --restart-rows: the restarts' evaluation at large N
    ->Args({20000, 256})
    ->Unit(benchmark::kMillisecond);

// Baseline: BM_TrainOneOutput (same output, start and evaluation budget).
void BM_SparseTrainOneOutput(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto& d = Data(n);
  const Eigen::VectorXd y = d.outputs.col(0);
  SparseFitOptions o;
  o.fit.restarts = 1;
  o.fit.max_evaluations = 100;
  o.inducing_size = state.range(1);
  SparseGpFitResult r;
  for (auto _ : state) {
    r = FitSparseGaussianProcess(d.inputs, y, o);
  }
  state.counters["neg_bound"] = -r.bound;
  state.counters["neg_bound_per_point"] = -r.bound / n;
  state.counters["evaluations"] = r.evaluations;
}
BENCHMARK(BM_SparseTrainOneOutput)
    ->ArgsProduct({{1000, 2000}, {128, 256}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Baseline: BM_PredictBatch/N/11 (exact, mean + variance, 3 outputs).
void BM_SparsePredictBatch(benchmark::State& state) {
  const RockMotionModel& model = SparseModel(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Eigen::MatrixXd& q = Queries(11).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    const PredictStatus s = model.PredictBatch(q, false, p);
    benchmark::DoNotOptimize(p.variance.data());
    if (!s.ok) state.SkipWithError(s.error.c_str());
  }
  state.SetItemsProcessed(state.iterations() * 11);
}
BENCHMARK(BM_SparsePredictBatch)->ArgsProduct({{1000, 2000}, {128, 256}})->Unit(benchmark::kMicrosecond);

// Baseline: BM_PredictBatchWithGradient/1000.
void BM_SparsePredictBatchWithGradient(benchmark::State& state) {
  const RockMotionModel& model = SparseModel(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  const Eigen::MatrixXd& q = Queries(11).inputs;
  BatchPrediction p;
  for (auto _ : state) {
    model.PredictBatch(q, true, p);
    benchmark::DoNotOptimize(p.variance_gradient.data());
  }
}
BENCHMARK(BM_SparsePredictBatchWithGradient)->Args({1000, 256})->Unit(benchmark::kMicrosecond);

// K rows added to a sparse model of N rows (one output), against its
// baseline BM_SparseRefit: conditioning on all N + K rows from scratch.
void BM_SparseAddRows(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  const int k = static_cast<int>(state.range(2));
  const auto& d = Data(n + k);
  std::string error;
  const auto base = SparseGaussianProcess::Create(d.inputs.topRows(n), d.outputs.col(0).head(n), Inducing(n, m),
                                                  TypicalHyperparameters()[0], &error);
  const Eigen::MatrixXd rows = d.inputs.bottomRows(k);
  const Eigen::VectorXd y = d.outputs.col(0).tail(k);
  for (auto _ : state) {
    state.PauseTiming();
    SparseGaussianProcess gp = *base;
    state.ResumeTiming();
    gp.AddRows(rows, y);
    benchmark::DoNotOptimize(&gp);
  }
}
BENCHMARK(BM_SparseAddRows)->Args({1000, 256, 1})->Args({1000, 256, 10})->Args({20000, 256, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_SparseRefit(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int m = static_cast<int>(state.range(1));
  const int k = static_cast<int>(state.range(2));
  const auto& d = Data(n + k);
  const Eigen::VectorXd y = d.outputs.col(0);
  for (auto _ : state) {
    std::string error;
    auto gp = SparseGaussianProcess::Create(d.inputs, y, Inducing(n, m), TypicalHyperparameters()[0], &error);
    benchmark::DoNotOptimize(&gp);
  }
}
BENCHMARK(BM_SparseRefit)->Args({1000, 256, 1})->Args({20000, 256, 1})->Unit(benchmark::kMicrosecond);

int WriteData(const std::string& dir) {
  for (int n : {250, 500, 1000, 2000, 5000}) {
    rockex::rig::Dataset d;
    d.inputs = Data(n).inputs;
    d.outputs = Data(n).outputs;
    rockex::rig::WriteDataset(d, dir + "/synthetic_" + std::to_string(n) + ".csv");
  }
  rockex::rig::Dataset q;
  q.inputs = Queries(11).inputs;
  q.outputs = Queries(11).outputs;
  rockex::rig::WriteDataset(q, dir + "/query_11.csv");
  std::cout << "wrote synthetic_{250,500,1000,2000,5000}.csv and query_11.csv to " << dir << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--write_data=", 13) == 0) return WriteData(argv[i] + 13);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
