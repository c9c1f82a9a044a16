// Sparse fit: raises the bound from its start, optimising Z beats keeping
// the k-means++ choice, the reported bound is the fitted model's, test
// error close to the exact GP's; the default M rule; restarts on a row
// subset then refined on all rows; threads do not change the model; bad
// input throws.
#include "gp/sparse_training.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "gp/metrics.h"
#include "gp/rock_motion_model.h"
#include "gp/sparse_gaussian_process.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

SparseFitOptions Options(Eigen::Index m, bool optimise_inducing) {
  SparseFitOptions o;
  o.fit.restarts = 1;
  o.fit.max_evaluations = 150;
  o.inducing_size = m;
  o.optimise_inducing = optimise_inducing;
  return o;
}

TEST(SparseTrainingTest, DefaultInducingSize) {
  EXPECT_EQ(DefaultInducingSize(10), 10);
  EXPECT_EQ(DefaultInducingSize(100), 64);
  EXPECT_EQ(DefaultInducingSize(1000), 125);
  EXPECT_EQ(DefaultInducingSize(2000), 250);
  EXPECT_EQ(DefaultInducingSize(20000), 256);
}

TEST(SparseTrainingTest, FitRaisesTheBoundAndOptimisingZHelps) {
  const auto data = testing::MakeSyntheticData(300, 21);
  const Eigen::VectorXd y = data.outputs.col(0);
  const SparseGpFitResult fixed_z = FitSparseGaussianProcess(data.inputs, y, Options(20, false));
  const SparseGpFitResult free_z = FitSparseGaussianProcess(data.inputs, y, Options(20, true));
  ASSERT_TRUE(fixed_z.ok) << fixed_z.error;
  ASSERT_TRUE(free_z.ok) << free_z.error;
  EXPECT_GT(fixed_z.bound, fixed_z.initial_bound);
  EXPECT_GT(free_z.bound, fixed_z.bound);  // same start; Z adds 160 free parameters
  EXPECT_EQ(free_z.inducing_inputs.rows(), 20);
  EXPECT_EQ(free_z.inducing_inputs.cols(), 8);
  // The reported (raw-unit) bound is that of the model the result describes.
  std::string error;
  const auto gp = SparseGaussianProcess::Create(data.inputs, y, free_z.inducing_inputs, free_z.hyperparameters, &error);
  ASSERT_TRUE(gp.has_value()) << error;
  EXPECT_NEAR(gp->bound(), free_z.bound, 1e-6 * std::abs(free_z.bound));
}

// On smooth data 60 inducing inputs for 400 rows come close to the exact
// GP fitted the same way: test NMSE within 50 % (relative) of the exact
// one's and NLPD within 0.3 nats, per output.
TEST(SparseTrainingTest, CloseToTheExactGpOnSmoothData) {
  const auto train = testing::MakeSyntheticData(400, 31);
  const auto test = testing::MakeSyntheticData(200, 32);
  FitOptions exact_options;
  exact_options.restarts = 1;
  const RockMotionFitResult exact = FitRockMotionModel(train.inputs, train.outputs, exact_options);
  const SparseRockMotionFitResult sparse =
      FitSparseRockMotionModel(train.inputs, train.outputs, Options(60, true));
  ASSERT_TRUE(exact.ok) << exact.error;
  ASSERT_TRUE(sparse.ok) << sparse.error;
  EXPECT_EQ(sparse.model->kind(), ModelKind::kSparseVariational);
  BatchPrediction pe, ps;
  ASSERT_TRUE(exact.model->PredictBatch(test.inputs, false, pe).ok);
  ASSERT_TRUE(sparse.model->PredictBatch(test.inputs, false, ps).ok);
  for (int j = 0; j < 3; ++j) {
    const double ybar = train.outputs.col(j).mean();
    const double nmse_e = NormalisedMeanSquaredError(test.outputs.col(j), pe.mean.col(j), ybar);
    const double nmse_s = NormalisedMeanSquaredError(test.outputs.col(j), ps.mean.col(j), ybar);
    const double nlpd_e = NegativeLogPredictiveDensity(test.outputs.col(j), pe.mean.col(j), pe.variance.col(j));
    const double nlpd_s = NegativeLogPredictiveDensity(test.outputs.col(j), ps.mean.col(j), ps.variance.col(j));
    EXPECT_LT(nmse_s, 1.5 * nmse_e) << "output " << j << ": sparse " << nmse_s << ", exact " << nmse_e;
    EXPECT_LT(nlpd_s, nlpd_e + 0.3) << "output " << j << ": sparse " << nlpd_s << ", exact " << nlpd_e;
    // Both bounds on log p(y): the sparse fit's is below the exact fit's maximum.
    EXPECT_LT(sparse.outputs[j].bound, -exact.outputs[j].nll) << "output " << j;
  }
}

// restart_rows: the restarts on a subset, then one refinement on all rows,
// reported as the last restart; the result's bound is that of all rows.
TEST(SparseTrainingTest, RestartsOnASubsetThenRefinedOnAllRows) {
  const auto data = testing::MakeSyntheticData(300, 41);
  const Eigen::VectorXd y = data.outputs.col(2);
  SparseFitOptions o = Options(20, true);
  o.fit.restarts = 2;
  o.fit.max_evaluations = 60;
  o.restart_rows = 100;
  o.refine_evaluations = 30;
  std::vector<FitProgress> seen;
  const SparseGpFitResult r = FitSparseGaussianProcess(data.inputs, y, o, [&](const FitProgress& p) { seen.push_back(p); });
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(seen.size(), 3u);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(seen[static_cast<std::size_t>(k)].restart, k);
    EXPECT_EQ(seen[static_cast<std::size_t>(k)].restarts, 3);
  }
  EXPECT_LE(seen[2].evaluations, 31);  // the refinement's budget (+ the start's value)
  EXPECT_LE(r.evaluations, 2 * 61 + 31);
  std::string error;
  const auto gp = SparseGaussianProcess::Create(data.inputs, y, r.inducing_inputs, r.hyperparameters, &error);
  ASSERT_TRUE(gp.has_value()) << error;
  EXPECT_NEAR(gp->bound(), r.bound, 1e-6 * std::abs(r.bound));  // all 300 rows, not the 100
  EXPECT_NEAR(seen[2].nll, -r.bound, 1e-6 * std::abs(r.bound));
}

// The outputs on several threads give the same model as one after the other.
TEST(SparseTrainingTest, ThreadsDoNotChangeTheModel) {
  const auto data = testing::MakeSyntheticData(150, 43);
  SparseFitOptions o = Options(15, true);
  o.fit.max_evaluations = 40;
  const SparseRockMotionFitResult one = FitSparseRockMotionModel(data.inputs, data.outputs, o);
  o.threads = 3;
  int calls = 0;
  const SparseRockMotionFitResult three =
      FitSparseRockMotionModel(data.inputs, data.outputs, o, [&](int, const FitProgress&) { ++calls; });
  ASSERT_TRUE(one.ok) << one.error;
  ASSERT_TRUE(three.ok) << three.error;
  EXPECT_EQ(calls, 3);  // one restart per output, under the lock
  for (int j = 0; j < kOutputDim; ++j) {
    const auto k = static_cast<std::size_t>(j);
    EXPECT_EQ(one.outputs[k].bound, three.outputs[k].bound) << j;
    EXPECT_EQ(one.outputs[k].inducing_inputs, three.outputs[k].inducing_inputs) << j;
    EXPECT_EQ(one.outputs[k].hyperparameters.length_scales, three.outputs[k].hyperparameters.length_scales) << j;
  }
}

TEST(SparseTrainingTest, BadInputThrows) {
  const auto data = testing::MakeSyntheticData(30);
  const Eigen::VectorXd y = data.outputs.col(1);
  EXPECT_THROW(FitSparseGaussianProcess(data.inputs, y, Options(31, true)), std::invalid_argument);
  EXPECT_THROW(FitSparseGaussianProcess(data.inputs, y, Options(-1, true)), std::invalid_argument);
  EXPECT_THROW(FitSparseGaussianProcess(data.inputs, y.head(29), Options(5, true)), std::invalid_argument);
  Eigen::MatrixXd x = data.inputs;
  x(0, 0) = std::nan("");
  EXPECT_THROW(FitSparseGaussianProcess(x, y, Options(5, true)), std::invalid_argument);
  SparseFitOptions o = Options(5, true);
  o.fit.restarts = 0;
  EXPECT_THROW(FitSparseGaussianProcess(data.inputs, y, o), std::invalid_argument);
  o = Options(5, true);
  o.refine_evaluations = 0;
  EXPECT_THROW(FitSparseGaussianProcess(data.inputs, y, o), std::invalid_argument);
  o = Options(5, true);
  o.threads = 0;
  EXPECT_THROW(FitSparseRockMotionModel(data.inputs, data.outputs, o), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::gp
