// The rock-motion model served over DDS: a BatchPredictor whose Predict is
// one request/reply round trip to a model_server (partition "model"), with a
// per-call timeout and failover to another live replica.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "dds/participant.h"
#include "dds/rpc_client.h"
#include "gp/predictor.h"

namespace rockex::model_client {

struct RemotePredictorOptions {
  std::chrono::milliseconds timeout{1000};  // per round trip
  std::string server;                       // "" = any live server (sticky, fails over)
  // After a timeout (or a "server busy"), retry once on another live server
  // when one exists: a control step should not go without a prediction
  // because one replica died. With another server to go to, the first
  // attempt gets `first_attempt_share` of `timeout` and the retry the rest,
  // so a call never takes longer than `timeout` either way.
  bool retry_on_other_server = true;
  double first_attempt_share = 0.5;  // in (0, 1]
};

class RemotePredictor final : public gp::BatchPredictor {
 public:
  RemotePredictor(const dds::Participant& participant, RemotePredictorOptions options = {});
  ~RemotePredictor() override;

  // Waits until a model server is matched on both rpc paths.
  bool WaitForServer(std::chrono::nanoseconds timeout);
  // The servers matched on both rpc paths now.
  std::vector<std::string> Servers() const;

  // One round trip (two on failover). !ok with the reason on timeout, no
  // server, a server error (NaN input, batch too large, ...) or a malformed
  // reply; `out` is then unchanged.
  gp::PredictStatus Predict(const Eigen::MatrixXd& inputs, bool want_gradient, gp::BatchPrediction& out) override;

  // About the last successful call.
  std::string last_server() const;
  std::string last_model_id() const;
  uint32_t last_model_version() const;
  // Round trips attempted so far (a failover counts two).
  uint64_t round_trips() const { return round_trips_.load(); }
  // Calls answered by another server after the first one failed them.
  uint64_t failovers() const { return failovers_.load(); }

 private:
  using Client = dds::RpcClient<rockex_PredictRequest, rockex_PredictReply>;
  RemotePredictorOptions options_;
  std::unique_ptr<Client> client_;
  mutable std::mutex mutex_;
  std::string last_server_, last_model_id_;
  uint32_t last_model_version_ = 0;
  std::atomic<uint64_t> round_trips_{0}, failovers_{0};
};

// Converts a reply into a BatchPrediction; false with `error` when its sizes
// disagree with n_points / want_gradient or it holds non-finite numbers.
bool ReplyToPrediction(const rockex_PredictReply& reply, std::size_t n_points, bool want_gradient,
                       gp::BatchPrediction& out, std::string& error);

}  // namespace rockex::model_client
