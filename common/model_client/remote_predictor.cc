#include "model_client/remote_predictor.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "dds/types.h"
#include "util/quote.h"

namespace rockex::model_client {
namespace {
template <class Seq>
bool SeqToMatrix(const Seq& s, std::size_t rows, std::size_t cols, Eigen::MatrixXd& m) {
  if (s._length != rows * cols || (rows * cols > 0 && s._buffer == nullptr)) return false;
  m.resize(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows; ++r) {
    for (std::size_t c = 0; c < cols; ++c) {
      const double v = s._buffer[r * cols + c];
      if (!std::isfinite(v)) return false;
      m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = v;
    }
  }
  return true;
}
}  // namespace

bool ReplyToPrediction(const rockex_PredictReply& reply, std::size_t n, bool want_gradient, gp::BatchPrediction& out,
                       std::string& error) {
  gp::BatchPrediction p;
  if (reply.n_points != n) {
    error = "reply has " + std::to_string(reply.n_points) + " points, asked for " + std::to_string(n);
    return false;
  }
  if (!SeqToMatrix(reply.mean, n, gp::kOutputDim, p.mean) ||
      !SeqToMatrix(reply.variance, n, gp::kOutputDim, p.variance)) {
    error = "reply mean/variance have the wrong size or non-finite values";
    return false;
  }
  if (want_gradient) {
    if (!SeqToMatrix(reply.mean_gradient, n, gp::kOutputDim * gp::kInputDim, p.mean_gradient) ||
        !SeqToMatrix(reply.variance_gradient, n, gp::kOutputDim * gp::kInputDim, p.variance_gradient)) {
      error = "reply gradients have the wrong size or non-finite values";
      return false;
    }
  }
  out = std::move(p);
  return true;
}

RemotePredictor::RemotePredictor(const dds::Participant& participant, RemotePredictorOptions options)
    : options_(std::move(options)), client_(std::make_unique<Client>(participant, dds::kModelPartition)) {
  if (!(options_.first_attempt_share > 0.0 && options_.first_attempt_share <= 1.0) ||
      options_.timeout <= std::chrono::milliseconds::zero()) {
    throw std::invalid_argument("RemotePredictor: timeout must be > 0 and first_attempt_share in (0, 1]");
  }
}

RemotePredictor::~RemotePredictor() = default;

std::vector<std::string> RemotePredictor::Servers() const { return client_->Servers(); }

bool RemotePredictor::WaitForServer(std::chrono::nanoseconds timeout) {
  return client_->WaitForServer(timeout, options_.server);
}

gp::PredictStatus RemotePredictor::Predict(const Eigen::MatrixXd& inputs, bool want_gradient,
                                           gp::BatchPrediction& out) {
  if (inputs.cols() != gp::kInputDim || inputs.rows() < 1) {
    return {false, "inputs must be n x 8 with n >= 1, got " + std::to_string(inputs.rows()) + " x " +
                       std::to_string(inputs.cols())};
  }
  const std::size_t n = static_cast<std::size_t>(inputs.rows());
  std::vector<double> row_major(n * gp::kInputDim);
  for (std::size_t r = 0; r < n; ++r) {
    for (int c = 0; c < gp::kInputDim; ++c) {
      row_major[r * gp::kInputDim + static_cast<std::size_t>(c)] = inputs(static_cast<Eigen::Index>(r), c);
    }
  }
  dds::Owned<rockex_PredictRequest> rq;
  rq->n_points = static_cast<uint32_t>(n);
  rq->want_gradient = want_gradient;
  dds::BorrowInto(rq->inputs, row_major);
  struct Unborrow {
    rockex_PredictRequest& r;
    ~Unborrow() { r.inputs = {}; }
  } unborrow{*rq};

  const auto start = std::chrono::steady_clock::now();
  const auto deadline = start + options_.timeout;
  // Another server to fail over to: the first attempt leaves time for it.
  const bool can_retry = options_.retry_on_other_server && options_.server.empty() && client_->Servers().size() > 1;
  const auto first_timeout =
      can_retry ? std::chrono::duration_cast<std::chrono::nanoseconds>(options_.timeout * options_.first_attempt_share)
                : std::chrono::duration_cast<std::chrono::nanoseconds>(options_.timeout);
  std::string first_error, first_server;
  for (int attempt = 0; attempt < (can_retry ? 2 : 1); ++attempt) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
    if (attempt > 0 && left <= std::chrono::nanoseconds::zero()) break;
    ++round_trips_;
    // The retry goes to the preferred server, which after a timeout is no
    // longer the one that failed (it is marked suspect, rpc_client.h); a busy one
    // may still be preferred, so then another live one.
    std::string target = options_.server;
    if (attempt > 0) {
      target = client_->PreferredServer();
      if (target == first_server) {
        for (const auto& s : client_->Servers()) {
          if (s != first_server) {
            target = s;
            break;
          }
        }
      }
    }
    auto r = client_->Call(*rq, attempt == 0 ? first_timeout : left, target);
    if (r.status == dds::RpcStatus::kOk) {
      std::string error;
      if (!ReplyToPrediction(*r.reply, n, want_gradient, out, error)) {
        return {false, "model server " + util::QuotePrefix(r.server_id, 64) + ": " + error};
      }
      if (attempt > 0) {
        ++failovers_;
        spdlog::warn("model server '{}' failed a call ({}); '{}' answered it {:.0f} ms after the call began",
                     first_server, first_error, r.server_id,
                     std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      }
      std::lock_guard lock(mutex_);
      last_server_ = r.server_id;
      last_model_id_ = r.reply->model_id;
      last_model_version_ = r.reply->model_version;
      return {};
    }
    if (r.status == dds::RpcStatus::kServerError) {
      // The server looked at the request and refused it: another replica would too.
      // Both strings come off the wire: escaped, so no control byte reaches a log or terminal.
      return {false, "model server " + util::QuotePrefix(r.server_id, 64) + ": " + util::QuotePrefix(r.error, 256)};
    }
    if (first_error.empty()) {
      first_error = std::string(dds::ToString(r.status)) + ": " + r.error;
      first_server = r.server_id;
    }
  }
  return {false, first_error.empty() ? "no model server" : first_error};
}

std::string RemotePredictor::last_server() const {
  std::lock_guard lock(mutex_);
  return last_server_;
}
std::string RemotePredictor::last_model_id() const {
  std::lock_guard lock(mutex_);
  return last_model_id_;
}
uint32_t RemotePredictor::last_model_version() const {
  std::lock_guard lock(mutex_);
  return last_model_version_;
}

}  // namespace rockex::model_client
