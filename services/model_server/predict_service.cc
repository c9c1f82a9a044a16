// The model server's request handling (predict_service.h).
#include "model_server/predict_service.h"

#include <cmath>

#include "model.h"
#include "rpc_status.h"

namespace rockex::model_server {
namespace {
PredictAnswer Refuse(PredictAnswer a, int32_t status, std::string why) {
  a.status = status;
  a.error = std::move(why);
  return a;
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

PredictAnswer HandlePredict(const ModelHolder& holder, const PredictLimits& limits, const PredictQuery& query) {
  const ServedModel served = holder.Current();
  PredictAnswer a;
  a.n_points = query.n_points;
  if (!served.model) return Refuse(std::move(a), rockex_PREDICT_NO_MODEL, "no model loaded");
  a.model_id = served.model->file_hash;
  a.model_version = served.version;
  const uint32_t n = query.n_points;
  if (n == 0) return Refuse(std::move(a), rockex_PREDICT_EMPTY_BATCH, "n_points is 0");
  if (n > limits.max_batch) {
    return Refuse(std::move(a), rockex_PREDICT_BATCH_TOO_LARGE,
                  "batch of " + std::to_string(n) + " points exceeds the limit of " + std::to_string(limits.max_batch));
  }
  if (query.inputs.size() != static_cast<std::size_t>(n) * gp::kInputDim) {
    return Refuse(std::move(a), rockex_PREDICT_BAD_INPUT_LENGTH,
                  "inputs has " + std::to_string(query.inputs.size()) + " values, expected 8 x " + std::to_string(n));
  }
  Eigen::MatrixXd x(n, gp::kInputDim);
  for (uint32_t r = 0; r < n; ++r) {
    for (int c = 0; c < gp::kInputDim; ++c) {
      const double v = query.inputs[static_cast<std::size_t>(r) * gp::kInputDim + static_cast<std::size_t>(c)];
      if (!std::isfinite(v)) {
        return Refuse(std::move(a), rockex_PREDICT_NON_FINITE_INPUT,
                      "input " + std::to_string(c) + " of point " + std::to_string(r) + " is not finite");
      }
      x(r, c) = v;
    }
  }
  const gp::PredictStatus st = served.model->model->PredictBatch(x, query.want_gradient, a.prediction);
  if (!st.ok) {
    a.prediction = {};
    return Refuse(std::move(a), rockex_PREDICT_FAILED, "prediction failed: " + st.error);
  }
  a.status = rockex_RPC_OK;
  return a;
}

}  // namespace rockex::model_server
