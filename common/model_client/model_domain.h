// Which model's domain applies, from the model servers' ModelStatus: the
// training range of the model that answers the predictor. The latest status
// per server is kept; the domain is that of the server the predictor used
// last (of any ready server before the first call), and changes when that
// server swaps models. One definition for the optimizer (the state domain
// it clamps its queries to, control::StateDomain) and the estimator (the
// lambda_r range and longest trained dL_b of its GP-UKF, from the status's input
// ranges: estimator::ModelDomainOf).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>

#include "control/optimizer.h"

namespace rockex::model_client {

// ModelStatus (idl/model.idl) without DDS: the fields the domain needs and
// what the model is (its kind, N and M, for logs and tools).
struct ModelStatusSample {
  std::string server_id;
  std::string model_id;
  bool ready = false;
  std::array<double, 8> input_min{};  // training range of xi, per input (all zeros: an older server)
  std::array<double, 8> input_max{};
  bool sparse = false;                // the model kind: sparse variational, else exact
  std::uint32_t training_size = 0;    // N
  std::uint32_t inducing_size = 0;    // M per output (the largest); 0 for an exact model
};

// The state domain (the first five inputs of xi) of a status; nullopt when
// it carries none (an older server publishes all zeros) or it is malformed
// (non-finite, min > max). min == max is a valid, constant input.
std::optional<control::StateDomain> DomainOf(const ModelStatusSample& status);

class ModelDomainTracker {
 public:
  // One status. Returns false when a ready status carries no usable domain
  // (DomainOf; the caller warns once per server: warn_about() tells whether to).
  bool Offer(const ModelStatusSample& status);
  // The status whose domain applies now, when it differs from the one
  // applied last (a new server, or its new model); nullopt otherwise or
  // without any. `last_server`: the server the predictor used last (""
  // before any call). Marks it applied.
  std::optional<ModelStatusSample> NextStatus(const std::string& last_server);
  // NextStatus's state domain (the optimizer's view).
  std::optional<control::StateDomain> Next(const std::string& last_server);
  bool applied() const { return !applied_.empty(); }
  // "server/model" of the domain applied last ("" before any).
  const std::string& applied_key() const { return applied_; }
  // True the first time it is asked about a server without a domain.
  bool warn_about(const std::string& server_id) { return warned_.insert(server_id).second; }

 private:
  std::map<std::string, ModelStatusSample> servers_;  // ready statuses with a domain
  std::set<std::string> warned_;
  std::string applied_;
};

}  // namespace rockex::model_client
