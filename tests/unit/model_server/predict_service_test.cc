// The model server's request handling on plain types: a valid query gives
// the model's own batch prediction; each bad query is refused with its
// PREDICT_* code; the DDS conversion copies the answer into a reply.
#include "model_server/predict_service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "dds/sample.h"
#include "model_server/predict_dds.h"
#include "unit/gp/synthetic_data.h"

namespace rockex::model_server {
namespace {

namespace fs = std::filesystem;

class PredictServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("predict_service_test_" + std::to_string(::getpid()) + ".pb");
    const auto data = gp::testing::MakeSyntheticData(30);
    gp::OutputHyperparameters hs;
    for (int j = 0; j < 3; ++j) {
      hs[j].signal_variance = 1e-4;
      hs[j].noise_variance = 1e-6;
      hs[j].length_scales = Eigen::VectorXd::Constant(8, 0.5);
    }
    std::string error;
    const auto model = gp::RockMotionModel::Create(data.inputs, data.outputs, hs, &error);
    ASSERT_TRUE(model) << error;
    gp::SaveModelFile(path_.string(), *model, gp::ModelProvenance{});
    inputs_.assign(2 * 8, 0.0);
    for (int k = 0; k < 8; ++k) inputs_[static_cast<std::size_t>(8 + k)] = data.inputs(0, k);
  }
  void TearDown() override { fs::remove(path_); }

  PredictQuery Query(uint32_t n, bool gradient = false) const {
    return PredictQuery{n, std::span<const double>(inputs_.data(), std::size_t{8} * n), gradient};
  }

  fs::path path_;
  std::vector<double> inputs_;
  ModelHolder holder_;
  PredictLimits limits_;
};

TEST_F(PredictServiceTest, AValidQueryGivesTheModelsPrediction) {
  holder_.Load(path_.string());
  const PredictAnswer a = HandlePredict(holder_, limits_, Query(2, true));
  ASSERT_EQ(a.status, rockex_RPC_OK) << a.error;
  EXPECT_EQ(a.n_points, 2u);
  EXPECT_EQ(a.model_version, 1u);
  EXPECT_EQ(a.model_id, holder_.Current().model->file_hash);
  Eigen::MatrixXd x = Eigen::Map<const Eigen::Matrix<double, 2, 8, Eigen::RowMajor>>(inputs_.data());
  gp::BatchPrediction direct;
  ASSERT_TRUE(holder_.Current().model->model->PredictBatch(x, true, direct).ok);
  EXPECT_EQ(a.prediction.mean, direct.mean);
  EXPECT_EQ(a.prediction.variance, direct.variance);
  EXPECT_EQ(a.prediction.mean_gradient, direct.mean_gradient);
  EXPECT_EQ(HandlePredict(holder_, limits_, Query(2)).prediction.mean_gradient.size(), 0);
}

TEST_F(PredictServiceTest, BadQueriesAreRefusedWithTheirCode) {
  EXPECT_EQ(HandlePredict(holder_, limits_, Query(1)).status, rockex_PREDICT_NO_MODEL);
  holder_.Load(path_.string());
  EXPECT_EQ(HandlePredict(holder_, limits_, Query(0)).status, rockex_PREDICT_EMPTY_BATCH);
  limits_.max_batch = 1;
  const PredictAnswer big = HandlePredict(holder_, limits_, Query(2));
  EXPECT_EQ(big.status, rockex_PREDICT_BATCH_TOO_LARGE);
  EXPECT_NE(big.error.find("limit of 1"), std::string::npos) << big.error;
  limits_.max_batch = 4096;
  PredictQuery short_inputs = Query(2);
  short_inputs.inputs = short_inputs.inputs.first(15);
  EXPECT_EQ(HandlePredict(holder_, limits_, short_inputs).status, rockex_PREDICT_BAD_INPUT_LENGTH);
  inputs_[11] = std::numeric_limits<double>::quiet_NaN();
  const PredictAnswer nan = HandlePredict(holder_, limits_, Query(2));
  EXPECT_EQ(nan.status, rockex_PREDICT_NON_FINITE_INPUT);
  EXPECT_EQ(nan.error, "input 3 of point 1 is not finite");
  EXPECT_EQ(nan.prediction.mean.size(), 0);
}

TEST_F(PredictServiceTest, TheDdsGlueCopiesTheAnswerIntoTheReply) {
  holder_.Load(path_.string());
  dds::Owned<rockex_PredictRequest> rq;
  rq->n_points = 2;
  rq->want_gradient = true;
  rq->inputs._buffer = static_cast<double*>(dds_alloc(sizeof(double) * inputs_.size()));
  rq->inputs._length = rq->inputs._maximum = static_cast<uint32_t>(inputs_.size());
  rq->inputs._release = true;
  std::copy(inputs_.begin(), inputs_.end(), rq->inputs._buffer);
  const PredictQuery q = QueryOf(*rq);
  EXPECT_EQ(q.inputs.size(), 16u);
  const PredictAnswer a = HandlePredict(holder_, limits_, q);
  dds::Owned<rockex_PredictReply> rp;
  ToDds(a, *rp);
  EXPECT_EQ(rp->status, rockex_RPC_OK);
  EXPECT_EQ(rp->n_points, 2u);
  EXPECT_EQ(rp->model_version, 1u);
  ASSERT_EQ(rp->mean._length, 6u);
  ASSERT_EQ(rp->mean_gradient._length, 48u);
  EXPECT_EQ(rp->mean._buffer[3], a.prediction.mean(1, 0));  // row-major: point 1, output 0
  EXPECT_EQ(rp->variance._buffer[5], a.prediction.variance(1, 2));

  dds::Owned<rockex_PredictReply> refused;
  PredictAnswer no;
  no.status = rockex_PREDICT_EMPTY_BATCH;
  no.error = std::string(300, 'e');
  ToDds(no, *refused);
  EXPECT_EQ(refused->status, rockex_PREDICT_EMPTY_BATCH);
  EXPECT_EQ(std::string(refused->error).size(), 256u);  // string<256>
  EXPECT_EQ(refused->mean._length, 0u);
  dds::Owned<rockex_PredictRequest> empty;  // no inputs buffer at all
  empty->n_points = 1;
  EXPECT_EQ(QueryOf(*empty).inputs.size(), 0u);
  EXPECT_EQ(HandlePredict(holder_, limits_, QueryOf(*empty)).status, rockex_PREDICT_BAD_INPUT_LENGTH);
}

}  // namespace
}  // namespace rockex::model_server
