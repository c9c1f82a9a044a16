#include "model_client/remote_predictor.h"

#include <cmath>
#include <vector>

#include "dds/types.h"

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
    : options_(std::move(options)), client_(std::make_unique<Client>(participant, dds::kModelPartition)) {}

RemotePredictor::~RemotePredictor() = default;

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

  const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
  std::string first_error;
  for (int attempt = 0; attempt < (options_.retry_on_other_server ? 2 : 1); ++attempt) {
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - std::chrono::steady_clock::now());
    if (attempt > 0 && (left <= std::chrono::nanoseconds::zero() || !options_.server.empty() ||
                        client_->Servers().empty())) {
      break;
    }
    ++round_trips_;
    auto r = client_->Call(*rq, attempt == 0 ? options_.timeout : left, options_.server);
    if (r.status == dds::RpcStatus::kOk) {
      std::string error;
      if (!ReplyToPrediction(*r.reply, n, want_gradient, out, error)) return {false, "model server " + r.server_id + ": " + error};
      std::lock_guard lock(mutex_);
      last_server_ = r.server_id;
      last_model_id_ = r.reply->model_id;
      last_model_version_ = r.reply->model_version;
      return {};
    }
    if (r.status == dds::RpcStatus::kServerError) {
      // The server looked at the request and refused it: another replica would too.
      return {false, "model server " + r.server_id + ": " + r.error};
    }
    if (first_error.empty()) first_error = std::string(dds::ToString(r.status)) + ": " + r.error;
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
