// Sparse GP predictor: mean and variance against Titsias' dense formulas;
// its bound equals the evaluator's; at Z = X it predicts as the exact GP;
// input gradients against finite differences; rows added in batches of
// K equal a refit on all rows to 1e-9; the packed variance equals the
// solves'; bad input throws.
#include "gp/sparse_gaussian_process.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "gp/collapsed_bound.h"
#include "gp/gaussian_process.h"
#include "gp/inducing_inputs.h"
#include "unit/gp/sparse_test_util.h"

namespace rockex::gp {
namespace {

using testing::DenseKuu;
using testing::HypFor;

SparseGaussianProcess MakeSparse(const Eigen::MatrixXd& x, const Eigen::VectorXd& y, const Eigen::MatrixXd& z,
                                 const GpHyperparameters& h) {
  std::string error;
  auto gp = SparseGaussianProcess::Create(x, y, z, h, &error);
  EXPECT_TRUE(gp.has_value()) << error;
  return *gp;
}

TEST(SparseGaussianProcessTest, PredictionMatchesDenseFormulas) {
  const auto train = testing::MakeSyntheticData(80, 1);
  const auto test = testing::MakeSyntheticData(9, 2);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = train.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    const Eigen::MatrixXd z = ChooseInducingInputs(train.inputs, 25, 4);
    const SparseGaussianProcess gp = MakeSparse(train.inputs, y, z, h);
    EXPECT_EQ(gp.training_size(), 80);
    EXPECT_EQ(gp.inducing_size(), 25);
    GpPrediction p;
    gp.Predict(test.inputs, false, p);
    // mean = m + Ksu S Kuf r / s, var = kss - Ksu Kuu^-1 Kus + Ksu S Kus + s, S = (Kuu + Kuf Kfu / s)^-1.
    const Eigen::MatrixXd kuu = DenseKuu(z, h);
    const Eigen::MatrixXd kuf = KernelMatrix(z, train.inputs, h);
    const Eigen::MatrixXd kus = KernelMatrix(z, test.inputs, h);
    const Eigen::MatrixXd s_mat = (kuu + kuf * kuf.transpose() / h.noise_variance).inverse();
    const Eigen::VectorXd r = y.array() - h.prior_mean;
    const Eigen::VectorXd mean = (kus.transpose() * s_mat * kuf * r / h.noise_variance).array() + h.prior_mean;
    const Eigen::VectorXd var = (h.signal_variance -
                                 (kus.transpose() * kuu.inverse() * kus).diagonal().array() +
                                 (kus.transpose() * s_mat * kus).diagonal().array()) +
                                h.noise_variance;
    const double y_scale = std::sqrt(h.signal_variance);
    for (int i = 0; i < 9; ++i) {
      EXPECT_NEAR(p.mean[i], mean[i], 1e-9 * y_scale) << "output " << out << " point " << i;
      EXPECT_NEAR(p.variance[i], var[i], 1e-9 * var[i]) << "output " << out << " point " << i;
    }
  }
}

TEST(SparseGaussianProcessTest, BoundEqualsTheEvaluators) {
  const auto data = testing::MakeSyntheticData(120);
  const Eigen::VectorXd y = data.outputs.col(2);
  const GpHyperparameters h = HypFor(y);
  const Eigen::MatrixXd z = ChooseInducingInputs(data.inputs, 30, 9);
  CollapsedBoundEvaluator evaluator(data.inputs, y);
  const BoundResult r = evaluator.Evaluate(h, z, false);
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(MakeSparse(data.inputs, y, z, h).bound(), r.value, 1e-10 * std::abs(r.value));
}

// With Z = X the sparse posterior is the exact one with Kff replaced by
// Kff (Kff + delta I)^-1 Kff, delta = 1e-6 sf^2: a relative change of order
// delta / sn^2 = 2e-5 in mean and variance.
TEST(SparseGaussianProcessTest, InducingInputsAtTheDataPredictAsTheExactGp) {
  const auto train = testing::MakeSyntheticData(70, 3);
  const auto test = testing::MakeSyntheticData(12, 4);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = train.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    std::string error;
    const auto exact = GaussianProcess::Create(train.inputs, y, h, &error);
    ASSERT_TRUE(exact.has_value()) << error;
    const SparseGaussianProcess sparse = MakeSparse(train.inputs, y, train.inputs, h);
    GpPrediction pe, ps;
    exact->Predict(test.inputs, false, pe);
    sparse.Predict(test.inputs, false, ps);
    for (int i = 0; i < 12; ++i) {
      EXPECT_NEAR(ps.mean[i], pe.mean[i], 1e-4 * std::sqrt(h.signal_variance)) << "output " << out;
      EXPECT_NEAR(ps.variance[i], pe.variance[i], 1e-4 * pe.variance[i]) << "output " << out;
    }
  }
}

TEST(SparseGaussianProcessTest, InputGradientsMatchFiniteDifferences) {
  const auto train = testing::MakeSyntheticData(90, 5);
  const auto test = testing::MakeSyntheticData(4, 6);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = train.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    const SparseGaussianProcess gp = MakeSparse(train.inputs, y, ChooseInducingInputs(train.inputs, 30, 8), h);
    GpPrediction p;
    gp.Predict(test.inputs, true, p);
    ASSERT_EQ(p.mean_gradient.rows(), 4);
    ASSERT_EQ(p.mean_gradient.cols(), 8);
    for (int i = 0; i < 4; ++i) {
      for (int d = 0; d < 8; ++d) {
        const double step = 1e-6 * h.length_scales[d];
        Eigen::MatrixXd qp = test.inputs.row(i), qm = test.inputs.row(i);
        qp(0, d) += step;
        qm(0, d) -= step;
        GpPrediction a, b;
        gp.Predict(qp, false, a);
        gp.Predict(qm, false, b);
        const double fd_mean = (a.mean[0] - b.mean[0]) / (2.0 * step);
        const double fd_var = (a.variance[0] - b.variance[0]) / (2.0 * step);
        // Per length scale: the change over the distance on which the GP varies.
        const double mean_scale = std::sqrt(h.signal_variance), var_scale = h.signal_variance;
        EXPECT_NEAR(p.mean_gradient(i, d) * h.length_scales[d], fd_mean * h.length_scales[d], 1e-6 * mean_scale)
            << "output " << out << " point " << i << " input " << d;
        EXPECT_NEAR(p.variance_gradient(i, d) * h.length_scales[d], fd_var * h.length_scales[d], 1e-6 * var_scale)
            << "output " << out << " point " << i << " input " << d;
      }
    }
  }
}

// Issue 19's incremental update: from N0 rows (also none), K rows at a time
// with the same hyperparameters and inducing inputs, equals a refit on
// all rows to 1e-9 (relative; the mean relative to sigma_f).
TEST(SparseGaussianProcessTest, AddedRowsEqualABatchRefit) {
  const auto all = testing::MakeSyntheticData(400, 7);
  const auto test = testing::MakeSyntheticData(15, 8);
  for (int out = 0; out < 3; ++out) {
    const Eigen::VectorXd y = all.outputs.col(out);
    const GpHyperparameters h = HypFor(y);
    const Eigen::MatrixXd z = ChooseInducingInputs(all.inputs, 70, 10);
    const SparseGaussianProcess batch = MakeSparse(all.inputs, y, z, h);
    for (int n0 : {0, 150}) {
      SparseGaussianProcess gp = MakeSparse(all.inputs.topRows(n0), y.head(n0), z, h);
      Eigen::Index next = n0;
      for (int k : {1, 7, 40, 1, 0, 1000}) {
        const Eigen::Index take = std::min<Eigen::Index>(k, 400 - next);
        gp.AddRows(all.inputs.middleRows(next, take), y.segment(next, take));
        next += take;
      }
      ASSERT_EQ(next, 400);
      EXPECT_EQ(gp.training_size(), 400);
      EXPECT_NEAR(gp.bound(), batch.bound(), 1e-9 * std::abs(batch.bound())) << "output " << out << " from " << n0;
      GpPrediction pi, pb;
      gp.Predict(test.inputs, true, pi);
      batch.Predict(test.inputs, true, pb);
      const double sf = std::sqrt(h.signal_variance);
      for (int i = 0; i < 15; ++i) {
        EXPECT_NEAR(pi.mean[i], pb.mean[i], 1e-9 * sf) << "output " << out << " from " << n0;
        EXPECT_NEAR(pi.variance[i], pb.variance[i], 1e-9 * pb.variance[i]) << "output " << out << " from " << n0;
      }
      EXPECT_LT((pi.mean_gradient - pb.mean_gradient).cwiseAbs().maxCoeff(),
                1e-9 * pb.mean_gradient.cwiseAbs().maxCoeff());
      EXPECT_LT((pi.variance_gradient - pb.variance_gradient).cwiseAbs().maxCoeff(),
                1e-9 * pb.variance_gradient.cwiseAbs().maxCoeff());
    }
  }
}

// The packed-inverse variance (no gradients, small batches) equals the
// triangular solves' (with gradients, or a batch above the packed limit),
// also after AddRows (solves until PreparePrediction packs again).
TEST(SparseGaussianProcessTest, PackedVarianceEqualsTheSolves) {
  const auto train = testing::MakeSyntheticData(120, 5);
  const auto test = testing::MakeSyntheticData(40, 6);
  const Eigen::VectorXd y = train.outputs.col(1);
  const GpHyperparameters h = HypFor(y);
  SparseGaussianProcess gp = MakeSparse(train.inputs.topRows(100), y.head(100),
                                        ChooseInducingInputs(train.inputs, 30, 7), h);
  auto check = [&](const char* when) {
    const Eigen::MatrixXd q = test.inputs.topRows(11);
    GpPrediction fast, solved, big;
    gp.Predict(q, false, fast);
    gp.Predict(q, true, solved);
    gp.Predict(test.inputs, false, big);  // 40 > kPackedInverseMaxBatch: the solves
    ASSERT_GT(test.inputs.rows(), SparseGaussianProcess::kPackedInverseMaxBatch);
    for (int i = 0; i < 11; ++i) {
      EXPECT_EQ(fast.mean[i], solved.mean[i]) << when;
      EXPECT_NEAR(fast.variance[i], solved.variance[i], 1e-12 * solved.variance[i]) << when << " point " << i;
      EXPECT_NEAR(fast.variance[i], big.variance[i], 1e-12 * big.variance[i]) << when << " point " << i;
    }
  };
  EXPECT_TRUE(gp.prediction_prepared());
  check("created");
  gp.AddRows(train.inputs.bottomRows(20), y.tail(20));
  EXPECT_FALSE(gp.prediction_prepared());
  check("rows added");
  gp.PreparePrediction();
  EXPECT_TRUE(gp.prediction_prepared());
  check("prepared again");
  // The packed state holds two packed inverses of about M^2 / 2 doubles each.
  EXPECT_GT(gp.state_bytes(), 2 * 30 * 30 * sizeof(double));
}

TEST(SparseGaussianProcessTest, BadInputThrowsAndLeavesTheModelUnchanged) {
  const auto data = testing::MakeSyntheticData(30);
  const Eigen::VectorXd y = data.outputs.col(0);
  const GpHyperparameters h = HypFor(y);
  const Eigen::MatrixXd z = data.inputs.topRows(5);
  std::string error;
  EXPECT_THROW(SparseGaussianProcess::Create(data.inputs, y.head(29), z, h, &error), std::invalid_argument);
  EXPECT_THROW(SparseGaussianProcess::Create(data.inputs, y, Eigen::MatrixXd(0, 8), h, &error), std::invalid_argument);
  EXPECT_THROW(SparseGaussianProcess::Create(data.inputs, y, z.leftCols(7), h, &error), std::invalid_argument);
  Eigen::VectorXd y_nan = y;
  y_nan[4] = std::nan("");
  EXPECT_THROW(SparseGaussianProcess::Create(data.inputs, y_nan, z, h, &error), std::invalid_argument);
  GpHyperparameters bad = h;
  bad.length_scales[3] = 0.0;
  EXPECT_THROW(SparseGaussianProcess::Create(data.inputs, y, z, bad, &error), std::invalid_argument);

  SparseGaussianProcess gp = MakeSparse(data.inputs, y, z, h);
  const double before = gp.bound();
  EXPECT_THROW(gp.AddRows(data.inputs.topRows(2), y.head(3)), std::invalid_argument);
  EXPECT_THROW(gp.AddRows(data.inputs.topRows(2).leftCols(7), y.head(2)), std::invalid_argument);
  Eigen::MatrixXd x_inf = data.inputs.topRows(2);
  x_inf(1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(gp.AddRows(x_inf, y.head(2)), std::invalid_argument);
  EXPECT_EQ(gp.bound(), before);
  EXPECT_EQ(gp.training_size(), 30);
}

}  // namespace
}  // namespace rockex::gp
