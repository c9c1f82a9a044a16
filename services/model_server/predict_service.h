// The model server's logic without DDS: holds the current model (hot
// swappable while requests are answered) and answers a prediction query,
// refusing bad ones with a reason. Plain types in and out; the DDS glue
// (predict_dds.h) turns a PredictRequest into a PredictQuery and a
// PredictAnswer into a PredictReply (it allocates the reply's sequences).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <span>
#include <string>

#include "gp/model_file.h"
#include "gp/predictor.h"

namespace rockex::model_server {

// The model in service and its version (1 for the first load, +1 per swap).
struct ServedModel {
  std::shared_ptr<const gp::LoadedModel> model;
  uint32_t version = 0;
  std::string path;
};

class ModelHolder {
 public:
  // Loads `path` and, only if it loads and checks, makes it current.
  // Throws gp::ModelFileError (the current model stays).
  ServedModel Load(const std::string& path);
  ServedModel Current() const;

 private:
  mutable std::mutex mutex_;
  ServedModel current_;
};

struct PredictLimits {
  uint32_t max_batch = 4096;  // points per request
};

// A PredictRequest's content (idl/model.idl).
struct PredictQuery {
  uint32_t n_points = 0;
  std::span<const double> inputs;  // row-major: point i is inputs[8 i, 8 i + 8)
  bool want_gradient = false;
};

// A PredictReply's content. status: RPC_OK (rpc_status.idl) or a
// PREDICT_* code (model.idl), with `error` saying why.
struct PredictAnswer {
  int32_t status = 0;
  std::string error;
  uint32_t n_points = 0;          // the query's
  std::string model_id;           // empty when no model is loaded
  uint32_t model_version = 0;
  gp::BatchPrediction prediction;  // RPC_OK only; gradients only when asked for
};

// The answer to `query`: the model's batch prediction, or a refusal: no
// model, n_points = 0 or above the limit, inputs length != 8 * n_points, a
// non-finite input, the model's numerical failure.
PredictAnswer HandlePredict(const ModelHolder& holder, const PredictLimits& limits, const PredictQuery& query);

}  // namespace rockex::model_server
