// Batched prediction (eq. 8-9): equals a dense-inverse computation, input
// gradients equal finite differences, bad input is a status. The sparse
// kind behind the same interface: each output is its sparse GP, rows
// added to the model equal a model created on all rows, and what is
// only for the other kind throws.
#include "gp/rock_motion_model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "gp/inducing_inputs.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::gp {
namespace {

OutputHyperparameters Hyps() {
  OutputHyperparameters hs;
  const double sf2[3] = {1e-4, 8e-5, 2e-3};
  const double sn2[3] = {3e-7, 2e-7, 3e-5};
  const double mean[3] = {0.005, 0.001, -0.002};
  for (int j = 0; j < 3; ++j) {
    hs[j].signal_variance = sf2[j];
    hs[j].noise_variance = sn2[j];
    hs[j].prior_mean = mean[j];
    hs[j].length_scales.resize(8);
    hs[j].length_scales << 0.08 + 0.01 * j, 0.05, 0.6, 1.2, 0.04, 1.3 - 0.2 * j, 0.01, 0.2;
  }
  return hs;
}

struct Fixture {
  testing::SyntheticData train = testing::MakeSyntheticData(80, 3);
  testing::SyntheticData query = testing::MakeSyntheticData(7, 11);
  std::unique_ptr<RockMotionModel> model;
  Fixture() {
    std::string error;
    model = RockMotionModel::Create(train.inputs, train.outputs, Hyps(), &error);
  }
};

TEST(RockMotionModelTest, BatchEqualsDenseInverse) {
  Fixture f;
  ASSERT_TRUE(f.model);
  BatchPrediction p;
  ASSERT_TRUE(f.model->Predict(f.query.inputs, false, p).ok);
  ASSERT_EQ(p.mean.rows(), 7);
  ASSERT_EQ(p.variance.cols(), 3);
  EXPECT_EQ(p.mean_gradient.size(), 0);
  for (int j = 0; j < 3; ++j) {
    const GpHyperparameters h = Hyps()[j];
    Eigen::MatrixXd k = KernelMatrix(f.train.inputs, f.train.inputs, h);
    k.diagonal().array() += h.noise_variance;
    const Eigen::MatrixXd kinv = k.inverse();
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd ks(80);
      for (int t = 0; t < 80; ++t) ks[t] = Kernel(f.query.inputs.row(i).transpose(), f.train.inputs.row(t).transpose(), h);
      const double mean = h.prior_mean + ks.dot(kinv * (f.train.outputs.col(j).array() - h.prior_mean).matrix());
      const double var = h.signal_variance - ks.dot(kinv * ks) + h.noise_variance;
      EXPECT_NEAR(p.mean(i, j), mean, 1e-9 * std::max(1.0, std::abs(mean))) << i << "," << j;
      EXPECT_NEAR(p.variance(i, j), var, 1e-9 * std::max(1.0, var)) << i << "," << j;
      // Relative check too: these outputs are small numbers.
      EXPECT_NEAR(p.mean(i, j), mean, 1e-6 * std::sqrt(h.signal_variance));
      EXPECT_NEAR(p.variance(i, j), var, 1e-6 * h.signal_variance);
    }
  }
}

TEST(RockMotionModelTest, InputGradientsMatchFiniteDifferences) {
  Fixture f;
  ASSERT_TRUE(f.model);
  BatchPrediction p;
  ASSERT_TRUE(f.model->Predict(f.query.inputs, true, p).ok);
  ASSERT_EQ(p.mean_gradient.cols(), 24);
  ASSERT_EQ(p.variance_gradient.rows(), 7);
  const Eigen::VectorXd half_width = (f.train.inputs.colwise().maxCoeff() - f.train.inputs.colwise().minCoeff()).transpose();
  for (int d = 0; d < 8; ++d) {
    const double step = 1e-5 * half_width[d];
    Eigen::MatrixXd xp = f.query.inputs, xm = f.query.inputs;
    xp.col(d).array() += step;
    xm.col(d).array() -= step;
    BatchPrediction pp, pm;
    ASSERT_TRUE(f.model->Predict(xp, false, pp).ok);
    ASSERT_TRUE(f.model->Predict(xm, false, pm).ok);
    for (int j = 0; j < 3; ++j) {
      const double sf2 = Hyps()[j].signal_variance;
      const double len = Hyps()[j].length_scales[d];
      for (int i = 0; i < 7; ++i) {
        const double fd_mean = (pp.mean(i, j) - pm.mean(i, j)) / (2 * step);
        const double fd_var = (pp.variance(i, j) - pm.variance(i, j)) / (2 * step);
        // Scale: a derivative of order sqrt(sf2)/l (mean) or sf2/l (variance).
        EXPECT_NEAR(p.mean_gradient(i, j * 8 + d), fd_mean, 1e-5 * std::sqrt(sf2) / len) << i << "," << j << "," << d;
        EXPECT_NEAR(p.variance_gradient(i, j * 8 + d), fd_var, 1e-5 * sf2 / len) << i << "," << j << "," << d;
      }
    }
  }
}

TEST(RockMotionModelTest, VarianceAtATrainingPointIsAboutTheNoise) {
  Fixture f;
  BatchPrediction p;
  ASSERT_TRUE(f.model->Predict(f.train.inputs.topRows(3), false, p).ok);
  for (int j = 0; j < 3; ++j) {
    EXPECT_GE(p.variance(0, j), Hyps()[j].noise_variance);
    EXPECT_LT(p.variance(0, j), Hyps()[j].noise_variance + 0.5 * Hyps()[j].signal_variance);
  }
}

TEST(RockMotionModelTest, BadInputIsAStatus) {
  Fixture f;
  BatchPrediction p;
  EXPECT_FALSE(f.model->Predict(Eigen::MatrixXd::Zero(2, 7), false, p).ok);
  EXPECT_FALSE(f.model->Predict(Eigen::MatrixXd::Zero(0, 8), false, p).ok);
  Eigen::MatrixXd x = f.query.inputs;
  x(1, 2) = std::nan("");
  const PredictStatus s = f.model->Predict(x, false, p);
  EXPECT_FALSE(s.ok);
  EXPECT_FALSE(s.error.empty());
}

TEST(RockMotionModelTest, CreateRejectsWrongShapes) {
  std::string error;
  EXPECT_THROW(RockMotionModel::Create(Eigen::MatrixXd::Zero(5, 8), Eigen::MatrixXd::Zero(4, 3), Hyps(), &error),
               std::invalid_argument);
  OutputHyperparameters bad = Hyps();
  bad[1].noise_variance = 0.0;
  EXPECT_THROW(RockMotionModel::Create(Eigen::MatrixXd::Zero(5, 8), Eigen::MatrixXd::Zero(5, 3), bad, &error),
               std::invalid_argument);
}

OutputInducingInputs Inducing(const Eigen::MatrixXd& x) {
  return {ChooseInducingInputs(x, 20, 1), ChooseInducingInputs(x, 25, 2), ChooseInducingInputs(x, 30, 3)};
}

TEST(RockMotionModelTest, SparseKindPredictsEachOutputWithItsSparseGp) {
  Fixture f;
  std::string error;
  const auto model = RockMotionModel::CreateSparse(f.train.inputs, f.train.outputs, Hyps(), Inducing(f.train.inputs), &error);
  ASSERT_TRUE(model) << error;
  EXPECT_EQ(model->kind(), ModelKind::kSparseVariational);
  EXPECT_STREQ(ModelKindName(model->kind()), "sparse_variational");
  EXPECT_EQ(model->training_size(), 80);
  BatchPrediction p;
  ASSERT_TRUE(model->Predict(f.query.inputs, true, p).ok);
  ASSERT_EQ(p.mean_gradient.cols(), 24);
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(model->sparse_output_gp(j).inducing_size(), 20 + 5 * j);
    GpPrediction g;
    model->sparse_output_gp(j).Predict(f.query.inputs, true, g);
    EXPECT_EQ(p.mean.col(j), g.mean);
    EXPECT_EQ(p.variance.col(j), g.variance);
    EXPECT_EQ(p.variance_gradient.middleCols(8 * j, 8), g.variance_gradient);
  }
  Eigen::MatrixXd x = f.query.inputs;
  x(0, 0) = std::nan("");
  EXPECT_FALSE(model->Predict(x, false, p).ok);
}

TEST(RockMotionModelTest, RowsAddedToASparseModelEqualOneCreatedOnAllRows) {
  Fixture f;
  std::string error;
  const OutputInducingInputs z = Inducing(f.train.inputs);
  const auto all = RockMotionModel::CreateSparse(f.train.inputs, f.train.outputs, Hyps(), z, &error);
  auto grown = RockMotionModel::CreateSparse(f.train.inputs.topRows(50), f.train.outputs.topRows(50), Hyps(), z, &error);
  ASSERT_TRUE(all && grown) << error;
  grown->AddRows(f.train.inputs.bottomRows(30), f.train.outputs.bottomRows(30));
  EXPECT_EQ(grown->training_size(), 80);
  EXPECT_EQ(grown->training_inputs(), f.train.inputs);
  EXPECT_EQ(grown->training_outputs(), f.train.outputs);
  BatchPrediction a, b;
  ASSERT_TRUE(all->Predict(f.query.inputs, false, a).ok);
  ASSERT_TRUE(grown->Predict(f.query.inputs, false, b).ok);
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT((a.mean.col(j) - b.mean.col(j)).cwiseAbs().maxCoeff(), 1e-9 * std::sqrt(Hyps()[j].signal_variance));
    EXPECT_LT(((a.variance.col(j) - b.variance.col(j)).array() / a.variance.col(j).array()).abs().maxCoeff(), 1e-9);
  }
  EXPECT_THROW(grown->AddRows(f.train.inputs.topRows(2), f.train.outputs.topRows(3)), std::invalid_argument);
  Eigen::MatrixXd bad = f.train.outputs.topRows(2);
  bad(1, 1) = std::nan("");
  EXPECT_THROW(grown->AddRows(f.train.inputs.topRows(2), bad), std::invalid_argument);
  EXPECT_EQ(grown->training_size(), 80);
}

TEST(RockMotionModelTest, WhatIsForOneKindThrowsOnTheOther) {
  Fixture f;
  std::string error;
  const auto sparse = RockMotionModel::CreateSparse(f.train.inputs, f.train.outputs, Hyps(), Inducing(f.train.inputs), &error);
  ASSERT_TRUE(sparse);
  EXPECT_THROW(sparse->output_gp(0), std::logic_error);
  EXPECT_THROW(sparse->CalibrateVariances(), std::logic_error);
  EXPECT_FALSE(sparse->variance_calibrated());
  EXPECT_THROW(f.model->sparse_output_gp(1), std::logic_error);
  EXPECT_THROW(f.model->AddRows(f.train.inputs.topRows(1), f.train.outputs.topRows(1)), std::logic_error);
  EXPECT_THROW(sparse->hyperparameters(3), std::out_of_range);
  EXPECT_GT(sparse->jitter(0), 0.0);  // Kuu's jitter is always there
  OutputInducingInputs narrow = Inducing(f.train.inputs);
  narrow[2] = narrow[2].leftCols(7);
  EXPECT_THROW(RockMotionModel::CreateSparse(f.train.inputs, f.train.outputs, Hyps(), narrow, &error),
               std::invalid_argument);
}

// The bucket-kinematic mean (mean_function.h): a prediction is m(xi) plus a
// zero-mean model's prediction of y - m(X); its input gradients are still
// exact; far from every training input it is m plus the constant prior.
TEST(RockMotionModelTest, AMeanFunctionModelPredictsTheMeanPlusTheResidualModel) {
  Fixture f;
  std::string error;
  const auto kin = RockMotionModel::Create(f.train.inputs, f.train.outputs, Hyps(), &error, MeanFunction::kBucketKinematic);
  const Eigen::MatrixXd m_train = EvaluateMean(MeanFunction::kBucketKinematic, f.train.inputs);
  const auto residual = RockMotionModel::Create(f.train.inputs, f.train.outputs - m_train, Hyps(), &error);
  ASSERT_TRUE(kin && residual) << error;
  EXPECT_EQ(kin->mean_function(), MeanFunction::kBucketKinematic);
  EXPECT_EQ(kin->training_outputs(), f.train.outputs);
  BatchPrediction a, r;
  ASSERT_TRUE(kin->Predict(f.query.inputs, true, a).ok);
  ASSERT_TRUE(residual->Predict(f.query.inputs, true, r).ok);
  const Eigen::MatrixXd m = EvaluateMean(MeanFunction::kBucketKinematic, f.query.inputs);
  EXPECT_LT((a.mean - (r.mean + m)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(a.variance, r.variance);
  for (int i = 0; i < 7; ++i) {  // m = [-dL cos phi, -dL sin phi, 0]
    EXPECT_DOUBLE_EQ(m(i, 0), -f.query.inputs(i, 6) * std::cos(f.query.inputs(i, 5)));
    EXPECT_DOUBLE_EQ(m(i, 1), -f.query.inputs(i, 6) * std::sin(f.query.inputs(i, 5)));
    EXPECT_EQ(m(i, 2), 0.0);
  }
  // Gradients against central differences, every input.
  for (int d = 0; d < 8; ++d) {
    const double step = 1e-6;
    Eigen::MatrixXd xp = f.query.inputs, xm = f.query.inputs;
    xp.col(d).array() += step;
    xm.col(d).array() -= step;
    BatchPrediction pp, pm;
    ASSERT_TRUE(kin->Predict(xp, false, pp).ok);
    ASSERT_TRUE(kin->Predict(xm, false, pm).ok);
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 7; ++i) {
        const double fd = (pp.mean(i, j) - pm.mean(i, j)) / (2 * step);
        EXPECT_NEAR(a.mean_gradient(i, j * 8 + d), fd, 1e-6 * (1.0 + std::abs(fd))) << i << "," << j << "," << d;
      }
    }
  }
  // Far from the data (x_rb 10 m away): the rock stays put, plus the prior constant.
  Eigen::MatrixXd far = f.query.inputs.topRows(1);
  far(0, 0) = 10.0;
  far(0, 5) = -0.7;
  far(0, 6) = 0.02;
  BatchPrediction pf;
  ASSERT_TRUE(kin->Predict(far, false, pf).ok);
  EXPECT_NEAR(pf.mean(0, 0), -0.02 * std::cos(-0.7) + Hyps()[0].prior_mean, 1e-12);
  EXPECT_NEAR(pf.mean(0, 1), -0.02 * std::sin(-0.7) + Hyps()[1].prior_mean, 1e-12);
  EXPECT_NEAR(pf.mean(0, 2), Hyps()[2].prior_mean, 1e-12);
}

TEST(RockMotionModelTest, ASparseMeanFunctionModelAddsRowsAsOneCreatedOnAllRows) {
  Fixture f;
  std::string error;
  const OutputInducingInputs z = Inducing(f.train.inputs);
  const auto all = RockMotionModel::CreateSparse(f.train.inputs, f.train.outputs, Hyps(), z, &error,
                                                 MeanFunction::kBucketKinematic);
  auto grown = RockMotionModel::CreateSparse(f.train.inputs.topRows(50), f.train.outputs.topRows(50), Hyps(), z, &error,
                                             MeanFunction::kBucketKinematic);
  ASSERT_TRUE(all && grown) << error;
  grown->AddRows(f.train.inputs.bottomRows(30), f.train.outputs.bottomRows(30));
  BatchPrediction a, b;
  ASSERT_TRUE(all->Predict(f.query.inputs, false, a).ok);
  ASSERT_TRUE(grown->Predict(f.query.inputs, false, b).ok);
  EXPECT_LT((a.mean - b.mean).cwiseAbs().maxCoeff(), 1e-9 * std::sqrt(Hyps()[0].signal_variance));
}

TEST(RockMotionModelTest, MeanFunctionNamesRoundTrip) {
  for (const MeanFunction m : {MeanFunction::kZero, MeanFunction::kBucketKinematic}) {
    EXPECT_EQ(ParseMeanFunction(MeanFunctionName(m)), m);
  }
  EXPECT_FALSE(ParseMeanFunction("kinematic").has_value());
}

}  // namespace
}  // namespace rockex::gp
