#include "model_server/predict_service.h"

#include <cmath>
#include <cstring>

#include "dds/sample.h"

namespace rockex::model_server {
namespace {
void Fail(rockex_PredictReply& reply, int32_t status, const std::string& why) {
  reply.status = status;
  dds::CopyString(reply.error, why);
}

void Assign(dds_sequence_double& seq, const Eigen::MatrixXd& m) {
  // Row-major: row i holds point i.
  const std::size_t n = static_cast<std::size_t>(m.size());
  seq._buffer = static_cast<double*>(dds_alloc(sizeof(double) * (n == 0 ? 1 : n)));
  seq._length = seq._maximum = static_cast<uint32_t>(n);
  seq._release = true;
  std::size_t k = 0;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) seq._buffer[k++] = m(r, c);
  }
}
}  // namespace

ServedModel ModelHolder::Load(const std::string& path) {
  auto loaded = std::make_shared<const gp::LoadedModel>(gp::LoadModelFile(path));
  std::lock_guard lock(mutex_);
  current_.model = std::move(loaded);
  current_.version += 1;
  current_.path = path;
  return current_;
}

ServedModel ModelHolder::Current() const {
  std::lock_guard lock(mutex_);
  return current_;
}

void HandlePredict(const ModelHolder& holder, const PredictLimits& limits, const rockex_PredictRequest& request,
                   rockex_PredictReply& reply) {
  const ServedModel served = holder.Current();
  reply.n_points = request.n_points;
  if (!served.model) return Fail(reply, rockex_PREDICT_NO_MODEL, "no model loaded");
  dds::CopyString(reply.model_id, served.model->file_hash);
  reply.model_version = served.version;
  const uint32_t n = request.n_points;
  if (n == 0) return Fail(reply, rockex_PREDICT_EMPTY_BATCH, "n_points is 0");
  if (n > limits.max_batch) {
    return Fail(reply, rockex_PREDICT_BATCH_TOO_LARGE,
                "batch of " + std::to_string(n) + " points exceeds the limit of " + std::to_string(limits.max_batch));
  }
  if (request.inputs._length != static_cast<uint64_t>(n) * gp::kInputDim || request.inputs._buffer == nullptr) {
    return Fail(reply, rockex_PREDICT_BAD_INPUT_LENGTH,
                "inputs has " + std::to_string(request.inputs._length) + " values, expected 8 x " + std::to_string(n));
  }
  Eigen::MatrixXd x(n, gp::kInputDim);
  for (uint32_t r = 0; r < n; ++r) {
    for (int c = 0; c < gp::kInputDim; ++c) {
      const double v = request.inputs._buffer[static_cast<std::size_t>(r) * gp::kInputDim + static_cast<std::size_t>(c)];
      if (!std::isfinite(v)) {
        return Fail(reply, rockex_PREDICT_NON_FINITE_INPUT,
                    "input " + std::to_string(c) + " of point " + std::to_string(r) + " is not finite");
      }
      x(r, c) = v;
    }
  }
  gp::BatchPrediction p;
  const gp::PredictStatus st = served.model->model->PredictBatch(x, request.want_gradient, p);
  if (!st.ok) return Fail(reply, rockex_PREDICT_FAILED, "prediction failed: " + st.error);
  Assign(reply.mean, p.mean);
  Assign(reply.variance, p.variance);
  if (request.want_gradient) {
    Assign(reply.mean_gradient, p.mean_gradient);
    Assign(reply.variance_gradient, p.variance_gradient);
  }
  reply.status = rockex_RPC_OK;
}

}  // namespace rockex::model_server
