// Benchmarks of the capture optimizer: time per control step and Predict
// calls / rows per step, against the cost of the model batches alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "control/model_engage.h"
#include "control/optimizer.h"
#include "unit/control/analytic_predictors.h"

namespace {

using namespace rockex;
using control::testing::DoubleWellPredictor;
using control::testing::StillRockPredictor;

// A GP-sized stand-in: mean_j = sum_i a_ij k(xi, X_i) with an ARD-SE kernel over
// N training points, variance_j = s - sum_i b_ij k(xi, X_i)^2 (floored), and
// exact input gradients: the arithmetic of a real GP prediction with the
// same N, without its training.
class KernelSumPredictor final : public gp::BatchPredictor {
 public:
  explicit KernelSumPredictor(int n) : x_(n, 8), a_(n, 3), b_(n, 3) {
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    const double lo[8] = {-0.1, -0.1, -0.5, -0.3, 0.05, -3.14, 0.0, -0.05};
    const double hi[8] = {0.2, 0.1, 0.5, 0.3, 0.25, 3.14, 0.02, 0.05};
    for (int i = 0; i < n; ++i) {
      for (int d = 0; d < 8; ++d) x_(i, d) = lo[d] + (hi[d] - lo[d]) * u01(rng);
      for (int j = 0; j < 3; ++j) {
        a_(i, j) = 0.01 * (u01(rng) - 0.5);
        b_(i, j) = 1e-6 * u01(rng) / n;
      }
    }
    inv_len2_ << 1 / (0.05 * 0.05), 1 / (0.05 * 0.05), 1 / 0.25, 1 / 0.25, 1 / (0.05 * 0.05), 1.0,
        1 / (0.01 * 0.01), 1 / (0.03 * 0.03);
  }
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool want_gradient, gp::BatchPrediction& out) override {
    ++calls;
    rows += in.rows();
    const Eigen::Index n = in.rows();
    out.mean.setZero(n, 3);
    out.variance.setConstant(n, 3, 2e-6);
    out.mean_gradient.setZero(want_gradient ? n : 0, 24);
    out.variance_gradient.setZero(want_gradient ? n : 0, 24);
    for (Eigen::Index r = 0; r < n; ++r) {
      const Eigen::RowVectorXd xi = in.row(r);
      for (Eigen::Index i = 0; i < x_.rows(); ++i) {
        const Eigen::Matrix<double, 1, 8> diff = xi - x_.row(i);
        const double k = std::exp(-0.5 * (diff.array().square() * inv_len2_.array()).sum());
        out.mean.row(r) += k * a_.row(i);
        out.variance.row(r) -= k * k * b_.row(i);
        if (want_gradient) {
          const Eigen::Matrix<double, 1, 8> dk = -k * diff.cwiseProduct(inv_len2_);
          for (int j = 0; j < 3; ++j) {
            out.mean_gradient.row(r).segment<8>(j * 8) += a_(i, j) * dk;
            out.variance_gradient.row(r).segment<8>(j * 8) -= 2.0 * k * b_(i, j) * dk;
          }
        }
      }
    }
    out.variance = out.variance.cwiseMax(1e-9);
    return {};
  }
  long calls = 0;
  long rows = 0;

 private:
  Eigen::MatrixXd x_, a_, b_;
  Eigen::Matrix<double, 1, 8> inv_len2_;
};

template <class Model>
void RunOptimize(benchmark::State& state, Model& model) {
  control::CaptureOptimizer opt(model, {});
  const ukf::RockState x(0.08, 0.01, 0.0, 0.0, 0.15);
  long calls = 0, rows = 0;
  for (auto _ : state) {
    const control::OptimizeResult r = opt.Optimize(x);
    benchmark::DoNotOptimize(r.cost);
    calls += r.predict_calls;
    rows += r.evaluations;
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["predict_calls_per_step"] = benchmark::Counter(calls / it);
  state.counters["rows_per_step"] = benchmark::Counter(rows / it);
}

void BM_OptimizeStillRock(benchmark::State& state) {
  StillRockPredictor model;
  RunOptimize(state, model);
}
BENCHMARK(BM_OptimizeStillRock)->Unit(benchmark::kMicrosecond);

void BM_OptimizeDoubleWell(benchmark::State& state) {
  DoubleWellPredictor model;
  RunOptimize(state, model);
}
BENCHMARK(BM_OptimizeDoubleWell)->Unit(benchmark::kMicrosecond);

// Model alone, the 128-row candidate batch with gradients: the baseline the optimizer's time compares to.
void BM_KernelSumCandidateBatch(benchmark::State& state) {
  KernelSumPredictor model(static_cast<int>(state.range(0)));
  control::CaptureOptimizer opt(model, {});
  Eigen::MatrixXd in(128, 8);
  in.leftCols(5).rowwise() = Eigen::RowVectorXd::Map(std::array<double, 5>{0.08, 0.01, 0.0, 0.0, 0.15}.data(), 5);
  in.rightCols(3) = opt.candidates();
  gp::BatchPrediction out;
  for (auto _ : state) {
    model.Predict(in, true, out);
    benchmark::DoNotOptimize(out.mean.data());
  }
}
BENCHMARK(BM_KernelSumCandidateBatch)->Arg(500)->ArgName("n_train")->Unit(benchmark::kMicrosecond);

void BM_OptimizeKernelSum(benchmark::State& state) {
  KernelSumPredictor model(static_cast<int>(state.range(0)));
  RunOptimize(state, model);
}
BENCHMARK(BM_OptimizeKernelSum)->Arg(500)->ArgName("n_train")->Unit(benchmark::kMicrosecond);

// One ENGAGE decision of the stage machine (optimizer included).
void BM_StageMachineEngageStep(benchmark::State& state) {
  StillRockPredictor model;
  control::CaptureOptimizer opt(model, {});
  control::ModelEngagePolicy policy(opt, {});
  control::ControllerInputs in;
  in.has_estimate = in.has_bucket = true;
  in.estimate = ukf::RockState(0.08, 0.01, 0.0, 0.0, 0.15);
  for (auto _ : state) {
    const control::EngageOutcome o = policy.Step(in, 0);
    benchmark::DoNotOptimize(o.move.dx_m);
  }
}
BENCHMARK(BM_StageMachineEngageStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
