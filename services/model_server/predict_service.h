// The model server's logic without DDS: holds the current model (hot
// swappable while requests are answered) and turns a PredictRequest into a
// PredictReply, refusing bad requests with a reason.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "dds/types.h"
#include "gp/model_file.h"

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

// Fills `reply` (mean, variance, gradients when asked, model id/version;
// status RPC_OK) or sets reply.status to the PREDICT_* code (idl/model.idl)
// with the reason: no model, n_points = 0 or above the limit, inputs length
// != 8 * n_points, non-finite input, the model's numerical failure.
void HandlePredict(const ModelHolder& holder, const PredictLimits& limits, const rockex_PredictRequest& request,
                   rockex_PredictReply& reply);

}  // namespace rockex::model_server
